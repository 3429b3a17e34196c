"""The LightningModule: the paper's loss, optimiser and schedule, and in-training evaluation."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch
from hydra.utils import instantiate
from torch.nn import functional as F

from motionlab.data.normalization import Normalization
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.evaluation.kinematics import euler_positions
from motionlab.evaluation.protocol import REPORT_MS, evaluate_windows, pick_ms, to_euler
from motionlab.evaluation.runner import euler_forecaster
from motionlab.plots import skeleton_strip


class MotionForecaster(L.LightningModule):
    """Trains a forecaster on standardised windows; scores it with the official protocol.

    Everything needed to evaluate a checkpoint later (model spec, normalisation
    statistics, actions, one-hot) is a hyperparameter, so it travels with the checkpoint.
    """

    def __init__(
        self,
        model: dict[str, Any],
        input_size: int,
        normalization: dict[str, list],
        actions: list[str],
        one_hot: bool,
        lr: float = 0.005,
        lr_decay: float = 0.95,
        lr_decay_steps: int = 10_000,
        log_strip: bool = True,
        row: str | None = None,
    ) -> None:
        super().__init__()
        self.save_hyperparameters()
        self.model = instantiate(model, input_size=input_size)
        self.normalization = Normalization.from_state_dict(normalization)
        self._val_errors: dict[str, dict[str, torch.Tensor]] = {}
        self._strip: tuple[str, tuple[torch.Tensor, ...]] | None = None

    def forward(self, observed: torch.Tensor, future_frames: int) -> torch.Tensor:
        return self.model(observed, future_frames)

    def training_step(self, batch: torch.Tensor, batch_idx: int) -> torch.Tensor:
        observed, targets = batch[:, :SOURCE_FRAMES], batch[:, SOURCE_FRAMES:]
        predicted = self.model(observed, targets.shape[1], targets=targets)
        # over every output column (label columns too, as the official loss) and step
        loss = F.mse_loss(predicted, targets)
        self.log("train/loss", loss, on_step=True, on_epoch=False, prog_bar=True)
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

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> None:
        """One action's 8 official windows, always forecast from the model's own output."""
        forecast = euler_forecaster(self.model, self.normalization)
        curves = evaluate_windows(forecast, {batch["action"]: batch["windows"]}, self.normalization)
        for metric, per_action in curves.items():
            self._val_errors.setdefault(metric, {}).update(per_action)
        if batch_idx == 0 and self.hparams.log_strip:
            self._strip = (batch["action"], self._first_window_positions(batch["windows"]))

    def _first_window_positions(self, windows: torch.Tensor):
        """Observed, true and predicted joint positions of one window, for the picture."""
        observed = windows[:1, :SOURCE_FRAMES]
        predicted = euler_forecaster(self.model, self.normalization)(
            observed, windows.shape[1] - SOURCE_FRAMES
        )
        truth = euler_positions(to_euler(windows[:1], self.normalization))[0].cpu()
        return truth[:SOURCE_FRAMES], truth[SOURCE_FRAMES:], euler_positions(predicted)[0].cpu()

    def on_validation_epoch_end(self) -> None:
        """Log every action x horizon and the averages: val/... (Euler), val_mm/... (3D)."""
        metrics = {}
        for metric, curves in self._val_errors.items():
            prefix = "val" if metric == "euler" else f"val_{metric}"
            picked = {a: pick_ms(curve) for a, curve in curves.items()}
            for action, values in picked.items():
                metrics.update({f"{prefix}/{action}/{ms}ms": v for ms, v in values.items()})
            for ms in REPORT_MS:
                values = [p[ms] for p in picked.values() if ms in p]
                if values:
                    metrics[f"{prefix}/average/{ms}ms"] = sum(values) / len(values)
        if metrics:
            self.log_dict(metrics, on_step=False, on_epoch=True)
        if "val/average/400ms" in metrics:
            self.log("val_avg_400ms", metrics["val/average/400ms"], prog_bar=True)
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
        """Plain SGD; the rate times 0.95 every 10k steps (official schedule)."""
        optimizer = torch.optim.SGD(self.parameters(), lr=self.hparams.lr)
        scheduler = torch.optim.lr_scheduler.StepLR(
            optimizer, step_size=self.hparams.lr_decay_steps, gamma=self.hparams.lr_decay
        )
        return {
            "optimizer": optimizer,
            "lr_scheduler": {"scheduler": scheduler, "interval": "step", "frequency": 1},
        }
