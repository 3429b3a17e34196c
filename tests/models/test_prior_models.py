"""The prior-work architectures (ERD, LSTM-3LR, S-RNN) and their peephole LSTM."""

from __future__ import annotations

import csv
import json

import pytest
import torch

from motionlab.data.synthetic import STILL_COLUMNS
from motionlab.models.prior_work.erd import ERD
from motionlab.models.prior_work.lstm import PeepholeLSTMCell
from motionlab.models.prior_work.lstm3lr import LSTM3LR
from motionlab.models.prior_work.srnn import NODE_TYPE, SRNN, edge_inputs

#: The standardised columns of the release (and of the synthetic data): every raw
#: column but the constant ones.
RAW_COLUMNS = [c for c in range(99) if c not in STILL_COLUMNS]


def lstm(inputs: int, hidden: int) -> int:
    """Parameters of a peephole LSTM: 4 gates' input and state weights and biases, and
    3 diagonal peepholes."""
    return 4 * hidden * (inputs + hidden) + 4 * hidden + 3 * hidden


def fc(inputs: int, outputs: int) -> int:
    return inputs * outputs + outputs


def count(model: torch.nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def test_erd_has_the_sizes_of_the_authors_code() -> None:
    """54 -> FC 500 -> FC 500 -> LSTM 1000 -> LSTM 1000 on 1500 -> FC 500, 100, 54."""
    expected = (
        fc(54, 500)
        + fc(500, 500)
        + lstm(500, 1000)
        + lstm(1500, 1000)
        + fc(2000, 500)
        + fc(500, 100)
        + fc(100, 54)
    )
    assert count(ERD(54)) == expected


def test_lstm3lr_has_the_sizes_of_the_authors_code() -> None:
    """54 -> LSTM 1000 -> LSTM 1000 on 1054 -> LSTM 1000 on 1054 -> FC 3000 -> 54."""
    expected = lstm(54, 1000) + 2 * lstm(1054, 1000) + fc(3000, 54)
    assert count(LSTM3LR(54)) == expected


def test_without_peepholes_the_cell_is_pytorchs_lstm_cell() -> None:
    """PyTorch's LSTMCell uses the same gate order (input, forget, cell, output)."""
    torch.manual_seed(0)
    cell = PeepholeLSTMCell(7, 5)
    with torch.no_grad():
        cell.peephole.zero_()
        cell.bias.uniform_(-0.5, 0.5)
    reference = torch.nn.LSTMCell(7, 5)
    with torch.no_grad():
        reference.weight_ih.copy_(cell.input_weight)
        reference.weight_hh.copy_(cell.state_weight)
        reference.bias_ih.copy_(cell.bias)
        reference.bias_hh.zero_()
    x, h, c = torch.randn(3, 7), torch.randn(3, 5), torch.randn(3, 5)
    ours, theirs = cell(x, (h, c)), reference(x, (h, c))
    assert torch.allclose(ours[0], theirs[0], atol=1e-6)
    assert torch.allclose(ours[1], theirs[1], atol=1e-6)


def test_peepholes_read_the_cell_state() -> None:
    torch.manual_seed(0)
    cell = PeepholeLSTMCell(4, 3)
    x, h, c = torch.randn(2, 4), torch.randn(2, 3), torch.randn(2, 3)
    with_peepholes = cell(x, (h, c))
    with torch.no_grad():
        cell.peephole.zero_()
    assert not torch.allclose(with_peepholes[0], cell(x, (h, c))[0])


def test_the_gradient_into_the_previous_state_is_clipped_elementwise() -> None:
    torch.manual_seed(0)
    clipped, free = PeepholeLSTMCell(4, 3, state_grad_clip=25.0), PeepholeLSTMCell(4, 3)
    free.load_state_dict(clipped.state_dict())
    x, h0, c0 = torch.randn(2, 4), torch.randn(2, 3), torch.randn(2, 3)
    grads = {}
    for name, cell in (("clipped", clipped), ("free", free)):
        h, c = h0.clone().requires_grad_(), c0.clone().requires_grad_()
        new_h, new_c = cell(x, (h, c))
        (1e4 * (new_h.sum() + new_c.sum())).backward()
        grads[name] = (h.grad, c.grad)
    assert grads["free"][1].abs().max() > 25  # there was something to clip
    for clipped_grad, free_grad in zip(grads["clipped"], grads["free"], strict=True):
        assert torch.equal(clipped_grad, free_grad.clamp(-25, 25))


@pytest.mark.parametrize(
    "model", [ERD(54, 8, 12, (8, 6)), LSTM3LR(54, 12), SRNN(54, RAW_COLUMNS, 8, 8, 8, (8, 6))]
)
def test_they_forecast_by_feeding_back_their_predictions(model) -> None:
    observed = torch.randn(2, 50, 54)
    forecast = model(observed, 25)
    assert forecast.shape == (2, 25, 54)
    # the first forecast frame is the step after the last observed frame; the second
    # reads the first
    state = model.initial_state(2, observed)
    for t in range(50):
        first, state = model.step(observed[:, t], state)
    second, _ = model.step(first, state)
    assert torch.allclose(forecast[:, 0], first) and torch.allclose(forecast[:, 1], second)


def test_the_noise_schedule_of_the_authors() -> None:
    from motionlab.training.callbacks import noise_at

    expected = {0: 1e-5, 249: 1e-5, 250: 0.01, 499: 0.01, 500: 0.05, 1000: 0.1, 1300: 0.2}
    expected |= {1999: 0.2, 2000: 0.3, 2500: 0.5, 3299: 0.5, 3300: 0.7, 15000: 0.7}
    assert {k: noise_at(k) for k in expected} == expected


def test_the_noise_changes_between_epochs_and_is_drawn_from_the_step() -> None:
    """With 3 batches an epoch, the change at 250 takes effect at step 252, the first
    step of an epoch; the same (seed, step) draws the same noise."""
    from types import SimpleNamespace

    from motionlab.training.callbacks import InputNoiseSchedule

    model = LSTM3LR(6, 4)
    module = SimpleNamespace(model=model, log=lambda *args, **kwargs: None)
    schedule = InputNoiseSchedule()
    batch = torch.zeros(2, 151, 6)

    def at(step: int, seed: int = 0) -> tuple[float, torch.Tensor]:
        trainer = SimpleNamespace(
            global_step=step, datamodule=SimpleNamespace(batches_per_epoch=3, seed=seed)
        )
        schedule.on_train_batch_start(trainer, module, batch, 0)
        return model.input_noise_std, model.noisy(torch.zeros(2, 150, 6))

    assert [at(k)[0] for k in (249, 250, 251, 252)] == [1e-5, 1e-5, 1e-5, 0.01]
    assert torch.equal(at(300)[1], at(300)[1])
    assert not torch.equal(at(300)[1], at(301)[1])
    assert not torch.equal(at(300)[1], at(300, seed=1)[1])


def test_input_noise_hits_half_of_the_frames_every_column() -> None:
    torch.manual_seed(0)
    model = LSTM3LR(54, 8)
    model.input_noise_std = 0.3
    frames = torch.zeros(200, 150, 54)
    noisy = model.noisy(frames)
    hit = (noisy != 0).any(dim=-1)
    assert hit.float().mean().item() == pytest.approx(0.5, abs=0.01)
    assert bool((noisy[hit] != 0).all())  # a chosen frame is noisy in every column
    assert noisy[hit].std().item() == pytest.approx(0.3, rel=0.02)
    model.input_noise_std = 0.0
    assert torch.equal(model.noisy(frames), frames)


def _small_srnn(width: int = 54) -> SRNN:
    return SRNN(width, RAW_COLUMNS, 8, 8, 8, (8, 6))


@pytest.mark.parametrize(
    ("build", "early_inputs_get_gradient"),
    [
        (lambda: ERD(54, 8, 10, (8, 6)), False),
        (lambda: LSTM3LR(54, 10), False),
        # its edges' FC outputs also skip past the LSTMs to the output layers
        (_small_srnn, True),
    ],
)
def test_truncation_keeps_the_early_steps_out_of_the_recurrent_layers(
    build, early_inputs_get_gradient
) -> None:
    """Theano's truncate_gradient, 150 steps, truncation 100: the loss counts every step,
    but the LSTMs learn only from the last 100, and no gradient passes through them into
    the first 50 steps' inputs."""
    torch.manual_seed(0)
    model = build()
    inputs = torch.randn(3, 150, 54, requires_grad=True)
    targets = torch.randn(3, 150, 54)

    def gradients(targets: torch.Tensor):
        model.zero_grad()
        inputs.grad = None
        model.next_frame_loss(inputs, targets).backward()
        grads = {name: p.grad.clone() for name, p in model.named_parameters()}
        lstm = {n: g for n, g in grads.items() if n in LSTM_PARAMETERS(model)}
        return lstm, {n: g for n, g in grads.items() if n not in lstm}, inputs.grad.clone()

    lstm, other, input_grad = gradients(targets)
    early, late = targets.clone(), targets.clone()
    early[:, 10] += 1.0  # only step 10's error changes
    late[:, 120] += 1.0
    lstm_early, other_early, _ = gradients(early)
    assert all(torch.equal(lstm[n], lstm_early[n]) for n in lstm)  # the LSTMs do not see it
    assert any(not torch.equal(other[n], other_early[n]) for n in other)  # layers above do
    lstm_late, _, _ = gradients(late)
    assert any(not torch.equal(lstm[n], lstm_late[n]) for n in lstm)
    reached = input_grad.abs().sum(dim=(0, 2))
    assert torch.all(reached[50:] > 0)
    assert (
        bool(torch.all(reached[:50] > 0))
        if early_inputs_get_gradient
        else bool(torch.all(reached[:50] == 0))
    )
    model.truncate = None  # without truncation the LSTMs see step 10 too
    lstm_full, _, _ = gradients(targets)
    lstm_full_early, _, _ = gradients(early)
    assert any(not torch.equal(lstm_full[n], lstm_full_early[n]) for n in lstm)


def LSTM_PARAMETERS(model: torch.nn.Module) -> set[str]:
    """Names of the parameters of the model's LSTM cells."""
    return {
        f"{prefix}.{name}"
        for prefix, module in model.named_modules()
        if isinstance(module, PeepholeLSTMCell)
        for name, _ in module.named_parameters()
    }


def test_srnn_has_the_sizes_of_the_authors_code() -> None:
    """Node widths 18 (torso), 10 (each arm), 8 (each leg); temporal edges FC 256-256;
    spatial edges FC 256-256 then LSTM 512 (output 768); node RNNs LSTM 512 on 256 +
    2 x 768, then FC 256, 100 and the node's columns. Arms share weights, legs too."""
    model = SRNN(54, RAW_COLUMNS)
    widths = {"torso": 18, "right_arm": 10, "left_arm": 10, "right_leg": 8, "left_leg": 8}
    assert {node: len(model.columns(node)) for node in widths} == widths
    width = {"torso": 18, "arm": 10, "leg": 8}
    temporal = sum(fc(w, 256) + fc(256, 256) for w in width.values())
    edge_types = [("torso", "arm"), ("torso", "leg"), ("arm", "arm"), ("leg", "leg")]
    spatial = sum(
        fc(width[a] + width[b], 256) + fc(256, 256) + lstm(256, 512) for a, b in edge_types
    )
    node_input = 256 + 2 * 768
    nodes = sum(
        lstm(node_input, 512) + fc(512 + node_input, 256) + fc(256, 100) + fc(100, w)
        for w in width.values()
    )
    assert count(model) == temporal + spatial + nodes


def test_srnn_edges_read_the_ends_in_the_order_of_their_type() -> None:
    """The first-named type's node first (the torso on torso-arm, from either end), the
    node's own first on arm-arm; summed over the torso's two arms."""
    assert edge_inputs("torso", ("torso", "arm")) == [("torso", "right_arm"), ("torso", "left_arm")]
    assert edge_inputs("left_arm", ("torso", "arm")) == [("torso", "left_arm")]
    assert edge_inputs("left_arm", ("arm", "arm")) == [("left_arm", "right_arm")]
    assert edge_inputs("right_leg", ("leg", "leg")) == [("right_leg", "left_leg")]
    assert edge_inputs("torso", ("arm", "arm")) == []
    model = _small_srnn()
    parts = {node: torch.randn(2, len(model.columns(node))) for node in NODE_TYPE}
    expected = torch.cat([2 * parts["torso"], parts["right_arm"] + parts["left_arm"]], dim=-1)
    assert torch.allclose(model.edge_input("torso", ("torso", "arm"), parts), expected)


def test_srnn_clips_each_node_types_gradient_on_its_own() -> None:
    """Its update is the sum of the torso's, the arms' and the legs' gradients, each
    clipped to norm 25; unclipped it is the total loss's gradient."""
    torch.manual_seed(0)
    model = _small_srnn()
    model.truncate = None
    params = list(model.parameters())

    def by_type(window: torch.Tensor) -> list[tuple[torch.Tensor, ...]]:
        losses = model.type_losses(window[:, :-1], window[:, 1:])
        return [
            torch.autograd.grad(loss, params, allow_unused=True, retain_graph=True)
            for loss in losses
        ]

    def total_norm(grads) -> torch.Tensor:
        return torch.linalg.vector_norm(torch.stack([g.norm() for g in grads if g is not None]))

    for scale, clipped in ((100.0, True), (1e-3, False)):
        window = torch.randn(2, 21, 54) * scale
        per_type = by_type(window)
        norms = [total_norm(grads) for grads in per_type]
        assert all(n > 25 for n in norms) if clipped else all(n < 25 for n in norms)
        model.zero_grad()
        model.training_loss(window).backward()
        for k, p in enumerate(params):
            expected = sum(
                grads[k] * min(1.0, 25.0 / norm.item())
                for grads, norm in zip(per_type, norms, strict=True)
                if grads[k] is not None
            )
            assert torch.allclose(p.grad, expected, rtol=1e-4, atol=1e-6)
    model.zero_grad()
    window = torch.randn(2, 21, 54) * 100
    loss = model.training_loss(window)
    assert loss.item() == pytest.approx(
        sum(model.type_losses(window[:, :-1], window[:, 1:])).item()
    )


def test_srnn_passes_label_columns_through() -> None:
    model = _small_srnn(54 + 2)
    frame = torch.randn(3, 56)
    predicted, _ = model.step(frame, model.initial_state(3, frame))
    assert torch.equal(predicted[:, 54:], frame[:, 54:])
    assert not torch.allclose(predicted[:, :54], frame[:, :54])


#: Each preset at toy sizes: the authors' regime, a few iterations on the synthetic data.
TINY = {
    "erd": ["model.encoder_size=8", "model.hidden_size=8", "model.decoder_sizes=[8,6]"],
    "lstm3lr": ["model.hidden_size=8"],
    "srnn": [
        "model.fc_size=8",
        "model.edge_lstm_size=8",
        "model.node_lstm_size=8",
        "model.decoder_sizes=[8,6]",
    ],
}


def test_each_prior_work_preset_trains_and_lands_in_the_report(tmp_path, command) -> None:
    """``python -m motionlab.train experiment=... data.action=walking`` for the three
    rows, then the report puts them beside the paper's."""
    out = tmp_path / "outputs"
    for experiment, sizes in TINY.items():
        done = command(
            "motionlab.train",
            f"experiment={experiment}",
            "data.action=walking",
            "data.synthetic=true",
            "batch_size=4",
            "trainer.max_steps=3",
            "trainer.val_check_interval=3",
            "trainer.enable_progress_bar=false",
            "eval_horizon_ms=400",
            f"paths.output_dir={out / experiment}",
            *sizes,
            cwd=tmp_path,
        )
        assert done.returncode == 0, done.stderr[-3000:]
        [found] = list((out / experiment).rglob("results.json"))
        results = json.loads(found.read_text())
        assert results["step"] == 3 and results["config"]["batch_size"] == 4
        assert results["config"]["optim"]["optimizer"]["momentum"] == 0.99
        assert results["config"]["data"]["window_frames"] == 151
    done = command("motionlab.report", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    with (out / "report.csv").open() as handle:
        rows = [r for r in csv.DictReader(handle) if r["action"] == "walking" and r["ms"] == "80"]
    by_row = {r["row"]: r for r in rows}
    paper = {"ERD": 0.93, "LSTM-3LR": 0.77, "SRNN": 0.81}  # Table 1, walking, 80 ms
    for row, printed in paper.items():
        assert float(by_row[row]["paper"]) == pytest.approx(printed)
        # runs on synthetic data are rows of their own, never set beside the paper's
        assert by_row[row]["ours"] in ("", None)
        assert by_row[f"{row} (synthetic data)"]["ours"] not in ("", None)
    differences = (out / "report.md").read_text().split("from the paper")[1].split("\n## ")[0]
    assert "SRNN" not in differences  # synthetic runs are not set beside the paper
    # the same runs as if on the real release: set beside the paper, with their budget
    real = tmp_path / "as_real"
    for found in out.rglob("results.json"):
        results = json.loads(found.read_text())
        results["config"]["data"]["synthetic"] = False
        results["row"] = results["row"].removesuffix(" (synthetic data)")
        (real / found.parent.relative_to(out)).mkdir(parents=True)
        (real / found.relative_to(out)).write_text(json.dumps(results))
    done = command("motionlab.report", str(real), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    far = (real / "report.md").read_text().split("from the paper")[1]
    assert "SRNN, walking" in far and "trained 3 of its authors' 15000 steps" in far


@pytest.mark.parametrize(
    "build",
    [
        lambda: ERD(54, 16, 24, (16, 8)),
        lambda: LSTM3LR(54, 24),
        lambda: SRNN(54, RAW_COLUMNS, 16, 24, 24, (16, 8)),
    ],
)
def test_bf16_training_defers_the_gate_weights_and_stays_as_close_to_fp32(build, monkeypatch):
    """On a CPU under bf16 autocast the gate products of a sequence run through deferred
    weights; the gradients are as close to fp32's as those of the plain bf16 products."""
    from motionlab.models.fused import deferred
    from motionlab.models.prior_work import lstm as lstm_module

    torch.manual_seed(0)
    model = build()
    model.truncate = 20
    window = torch.randn(4, 31, 54)
    built = []
    monkeypatch.setattr(
        deferred.DeferredWeight, "__init__", _counting(deferred.DeferredWeight.__init__, built)
    )

    def gradients(bf16: bool) -> torch.Tensor:
        model.zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            loss = model.training_loss(window)
        loss.backward()
        return torch.cat([p.grad.flatten() for p in model.parameters()])

    fp32 = gradients(False)
    assert not built
    deferred_bf16 = gradients(True)
    assert len(built) == len(model.deferrable_cells()) > 0
    monkeypatch.setattr(lstm_module, "wants_deferred_weights", lambda like: False)
    plain_bf16 = gradients(True)

    def error(grads: torch.Tensor) -> float:
        return ((grads - fp32).norm() / fp32.norm()).item()

    assert error(deferred_bf16) < 0.05
    assert error(deferred_bf16) < 1.5 * error(plain_bf16) + 1e-3


def _counting(init, calls: list):
    def counted(self, *args, **kwargs):
        calls.append(1)
        init(self, *args, **kwargs)

    return counted
