"""The LightningModule: any forecaster's training loop, and in-training evaluation."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch
from hydra.utils import instantiate

from motionlab.data.normalization import Normalization
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.drawing.poses import skeleton_strip
from motionlab.evaluation.forecast import protocol_forecaster, window_positions
from motionlab.evaluation.scoring import REPORT_MS, evaluate_windows, pick_ms
from motionlab.models.contract import model_loss, space_of
from motionlab.training.forecaster_config import build_forecaster


def scalar_prefix(metric: str) -> str:
    """The prefix of a metric's logged scalars: ``val`` for the Euler-angle error (the
    paper's, the curves TensorBoard shows first), ``val_<metric>`` for the others."""
    return "val" if metric == "euler" else f"val_{metric}"


def validation_metrics(errors: dict[str, dict[str, torch.Tensor]]) -> dict[str, float]:
    """The scalars an evaluation on the protocol logs, from {metric: {action: per-frame
    error}}: ``val/<action>/<ms>ms`` and ``val/average/<ms>ms`` for the Euler-angle error,
    ``val_<metric>/...`` for the others (``val_mm``, ``val_mpjpe``)."""
    metrics = {}
    for metric, curves in errors.items():
        prefix = scalar_prefix(metric)
        picked = {a: pick_ms(curve) for a, curve in curves.items()}
        for action, values in picked.items():
            metrics.update({f"{prefix}/{action}/{ms}ms": v for ms, v in values.items()})
        for ms in REPORT_MS:
            values = [p[ms] for p in picked.values() if ms in p]
            if values:
                metrics[f"{prefix}/average/{ms}ms"] = sum(values) / len(values)
    return metrics


class MotionForecaster(L.LightningModule):
    """Trains any forecaster (:mod:`motionlab.models.contract`) on the training windows,
    in the space it declares; scores it with the official protocol.

    Everything needed to evaluate a checkpoint later (model config, normalisation
    statistics, actions, one-hot, and ``data_settings``: the run's data options but its
    path, so that a run allowed a partial copy is scored the same way) is a
    hyperparameter, so it travels with the checkpoint.
    ``optim`` holds the optimiser and schedule as Hydra partials (``conf/optim/``).
    """

    def __init__(
        self,
        model: dict[str, Any],
        data_width: int,
        normalization: dict[str, list],
        actions: list[str],
        one_hot: bool,
        optim: dict[str, Any],
        log_strip: bool = True,
        row: str | None = None,
        data_settings: dict[str, Any] | None = None,
    ) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.model, self.input_size = build_forecaster(
            model, data_width, raw_columns=normalization["dims_to_use"]
        )
        self.space = space_of(self.model)
        self.normalization = Normalization.from_state_dict(normalization)
        self._val_errors: dict[str, dict[str, torch.Tensor]] = {}
        self._strip: tuple[str, tuple[torch.Tensor, ...]] | None = None

    def forward(self, observed: torch.Tensor, future_frames: int) -> torch.Tensor:
        return self.model(observed, future_frames)

    def training_step(self, batch: torch.Tensor, batch_idx: int) -> torch.Tensor:
        """``batch``: training windows in the model's space (the data module serves them so,
        :meth:`MotionDataModule.serve_space`)."""
        frames = batch
        own_loss = getattr(self.model, "training_loss", None)
        if callable(own_loss):  # a model with its own training objective (next-frame models)
            loss = own_loss(frames)
        else:
            observed, targets = frames[:, :SOURCE_FRAMES], frames[:, SOURCE_FRAMES:]
            predicted = self.model(observed, targets.shape[1], targets=targets)
            # by default over every output column (label columns too, as the official loss)
            loss = model_loss(self.model, predicted, targets)
        # averaged over the processes of a data-parallel run: the global batch's loss
        self.log("train/loss", loss, on_step=True, on_epoch=False, prog_bar=True, sync_dist=True)
        return loss

    def configure_gradient_clipping(
        self,
        optimizer: torch.optim.Optimizer,
        gradient_clip_val: float | None = None,
        gradient_clip_algorithm: str | None = None,
    ) -> None:
        """Clip as configured (``trainer.gradient_clip_val``) and log the global gradient
        norm before clipping, which the norm clip computes anyway (one pass, not two)."""
        params = [p for p in self.parameters() if p.grad is not None]
        if not params:
            return
        if gradient_clip_val and gradient_clip_algorithm in (None, "norm"):
            norm = torch.nn.utils.clip_grad_norm_(params, gradient_clip_val)
        else:
            norm = torch.nn.utils.get_total_norm([p.grad for p in params])
            self.clip_gradients(optimizer, gradient_clip_val, gradient_clip_algorithm)
        self.log("train/grad_norm", norm, on_step=True, on_epoch=False)

    def protocol_errors(
        self, action: str, windows: torch.Tensor
    ) -> dict[str, dict[str, torch.Tensor]]:
        """One action's official windows scored, always forecast from the model's own
        output: {metric: {action: per-frame error}}."""
        forecast = protocol_forecaster(self.model, self.normalization)
        return evaluate_windows(forecast, {action: windows}, self.normalization)

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> None:
        """One action's 8 official windows (:meth:`protocol_errors`)."""
        curves = self.protocol_errors(batch["action"], batch["windows"])
        for metric, per_action in curves.items():
            self._val_errors.setdefault(metric, {}).update(per_action)
        if batch_idx == 0 and self.hparams.log_strip:
            strip = window_positions(self.model, batch["windows"], self.normalization)
            self._strip = (batch["action"], strip)

    def on_validation_epoch_end(self) -> None:
        """Log every action x horizon and the averages: val/... (Euler), val_mm/... (3D)."""
        metrics = validation_metrics(self._val_errors)
        if metrics:
            self.log_dict(metrics, on_step=False, on_epoch=True)
        if "val/average/400ms" in metrics:
            self.log("val_avg_400ms", metrics["val/average/400ms"], prog_bar=True)
        elif "val_mpjpe/average/400ms" in metrics:  # a model in 3D: no Euler angles
            self.log("val_mpjpe_400ms", metrics["val_mpjpe/average/400ms"], prog_bar=True)
        self._val_errors = {}
        self._log_strip()

    def _log_strip(self) -> None:
        """The first action's first window as a skeleton strip in TensorBoard's Images tab."""
        strip, self._strip = self._strip, None
        experiment = getattr(self.logger, "experiment", None)
        if strip is None or not hasattr(experiment, "add_figure"):
            return
        action, (observed, truth, predicted) = strip
        figure = skeleton_strip(
            observed, truth, predicted, title=f"{action}, step {self.global_step}"
        )
        experiment.add_figure(
            f"forecast/{action}", figure, global_step=self.global_step, close=True
        )

    def configure_optimizers(self) -> dict[str, Any]:
        """The configured optimiser and schedule (default: the paper's plain SGD, the rate
        x0.95 every 10k steps), the schedule stepped every ``interval``."""
        optim = self.hparams.optim
        optimizer = instantiate(optim["optimizer"])(self.parameters())
        if not optim.get("scheduler"):
            return {"optimizer": optimizer}
        scheduler = instantiate(optim["scheduler"])(optimizer)
        return {
            "optimizer": optimizer,
            "lr_scheduler": {
                "scheduler": scheduler,
                "interval": optim.get("interval", "step"),
                "frequency": 1,
            },
        }
