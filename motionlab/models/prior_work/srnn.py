"""S-RNN, the structural RNN of Jain et al. (CVPR 2016) on its "simple" graph of the human
body, as its authors' code builds it for Human3.6M (Table 1's "SRNN" row).

The body is five nodes, each owning a slice of the pose's raw exp-map columns: the torso
(0-5 and 36-50: global translation and rotation, spine, neck, head), the right arm (75-98),
the left arm (51-74), the right leg (6-20) and the left leg (21-35). On the release's data
that is 18, 10, 10, 8 and 8 of the 54 standardised columns. The two arms are one node
type and share weights, as do the two legs. Every frame, each node reads

- its temporal edge, its own columns of the frame: FC 256, ReLU -> FC 256;
- one spatial edge per edge type it touches (torso-arm, torso-leg, arm-arm, leg-leg):
  the two end nodes' columns concatenated, the node of the type named first first (for
  arm-arm and leg-leg the node's own first), summed over the node's neighbours of that
  type (the torso's two arms, its two legs): FC 256, ReLU -> FC 256 -> LSTM 512, giving
  [LSTM output; FC output] (768);

and then its node RNN reads all its edges' outputs (256 + 2 x 768): LSTM 512 ->
[LSTM output; its input] -> FC 256, ReLU -> FC 100, ReLU -> FC to the node's columns.
The five outputs together are the next frame. An edge type's weights are shared by every
node that has it (the torso-arm edge of the torso and of both arms); each (node, edge)
keeps its own LSTM state. (The order of the node RNN's inputs differs from the authors'
concatenation, which only permutes its weights.)

Training is the shared next-frame regime (:mod:`motionlab.models.prior_work.next_frame`) with the
authors' split of the objective: each node type has its own loss (its nodes' squared
error summed over frames and columns, averaged over the batch and the type's nodes) whose
gradient is clipped to norm ``type_grad_clip`` on its own, and the three clipped
gradients are summed. Their code applied the three updates one after another, each with
its own momentum; with one learning rate and momentum a single velocity fed the sum is
the sum of the three velocities, so the one difference is that here all three gradients
are taken at the same weights.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch import nn

from motionlab.errors import ConfigError
from motionlab.models.prior_work.lstm import PeepholeLSTMCell, uniform_linear
from motionlab.models.prior_work.next_frame import NextFrameForecaster, squared_error

#: Each node's raw exp-map columns (of the release's 99).
BODY_PARTS: dict[str, tuple[int, ...]] = {
    "torso": (*range(0, 6), *range(36, 51)),
    "right_arm": tuple(range(75, 99)),
    "left_arm": tuple(range(51, 75)),
    "right_leg": tuple(range(6, 21)),
    "left_leg": tuple(range(21, 36)),
}
NODE_TYPE = {
    "torso": "torso",
    "right_arm": "arm",
    "left_arm": "arm",
    "right_leg": "leg",
    "left_leg": "leg",
}
#: The simple graph's spatial edges.
EDGES = (
    ("torso", "right_arm"),
    ("torso", "left_arm"),
    ("torso", "right_leg"),
    ("torso", "left_leg"),
    ("right_arm", "left_arm"),
    ("right_leg", "left_leg"),
)
#: Spatial edge types, each named (first type, second type).
EDGE_TYPES = (("torso", "arm"), ("torso", "leg"), ("arm", "arm"), ("leg", "leg"))


def edge_type(node: str, neighbour: str) -> tuple[str, str]:
    """The type of the edge between two nodes."""
    pair = (NODE_TYPE[node], NODE_TYPE[neighbour])
    return pair if pair in EDGE_TYPES else pair[::-1]


def edge_inputs(node: str, edge: tuple[str, str]) -> list[tuple[str, str]]:
    """The (first, second) node pairs whose concatenated columns, summed, are ``node``'s
    input on its edge of type ``edge``: the node of the type named first comes first, the
    node itself first when both ends have one type."""
    pairs = []
    for a, b in EDGES:
        if node not in (a, b):
            continue
        neighbour = b if a == node else a
        if edge_type(node, neighbour) != edge:
            continue
        own_first = NODE_TYPE[node] == edge[0]
        pairs.append((node, neighbour) if own_first else (neighbour, node))
    return pairs


def _name(edge: tuple[str, str]) -> str:
    return "_".join(edge)


class SRNN(NextFrameForecaster):
    """Edge RNNs and node RNNs over the five body parts; sizes default to the authors'."""

    name = "srnn"

    def __init__(
        self,
        input_size: int,
        raw_columns: Sequence[int],
        fc_size: int = 256,
        edge_lstm_size: int = 512,
        node_lstm_size: int = 512,
        decoder_sizes: tuple[int, int] = (256, 100),
        state_grad_clip: float | None = 25.0,
        type_grad_clip: float | None = 25.0,
    ) -> None:
        super().__init__()
        self.type_grad_clip = type_grad_clip
        positions = _node_positions(raw_columns)
        pose = [p for node in BODY_PARTS for p in positions[node]]
        labels = [p for p in range(input_size) if p >= len(raw_columns)]
        # the nodes' outputs (and the label columns, passed through) back in column order
        self.register_buffer("_order", torch.argsort(torch.tensor(pose + labels)), persistent=False)
        for node, found in positions.items():
            self.register_buffer(f"_cols_{node}", torch.tensor(found), persistent=False)
        self.register_buffer("_labels", torch.tensor(labels, dtype=torch.long), persistent=False)
        self.types: dict[str, list[str]] = {}
        for node, kind in NODE_TYPE.items():
            self.types.setdefault(kind, []).append(node)
        width = {kind: len(positions[nodes[0]]) for kind, nodes in self.types.items()}
        for kind, nodes in self.types.items():
            if len({len(positions[n]) for n in nodes}) > 1:
                raise ConfigError(
                    f"S-RNN: the {kind} nodes {nodes} have different numbers of non-constant "
                    "columns, so they cannot share weights"
                )
        self.edges_of = {
            kind: [e for e in EDGE_TYPES if kind in e] for kind in self.types
        }  # torso: torso-arm, torso-leg; arm: torso-arm, arm-arm; leg: torso-leg, leg-leg

        def two_fc(inputs: int) -> nn.Sequential:
            return nn.Sequential(
                uniform_linear(inputs, fc_size), nn.ReLU(), uniform_linear(fc_size, fc_size)
            )

        self.temporal = nn.ModuleDict({kind: two_fc(width[kind]) for kind in self.types})
        self.edge_fc = nn.ModuleDict(
            {_name(e): two_fc(width[e[0]] + width[e[1]]) for e in EDGE_TYPES}
        )
        self.edge_lstm = nn.ModuleDict(
            {
                _name(e): PeepholeLSTMCell(fc_size, edge_lstm_size, state_grad_clip)
                for e in EDGE_TYPES
            }
        )
        edge_out = edge_lstm_size + fc_size
        node_in = {kind: fc_size + len(self.edges_of[kind]) * edge_out for kind in self.types}
        self.node_lstm = nn.ModuleDict(
            {
                kind: PeepholeLSTMCell(node_in[kind], node_lstm_size, state_grad_clip)
                for kind in self.types
            }
        )
        first, second = decoder_sizes
        self.node_out = nn.ModuleDict(
            {
                kind: nn.Sequential(
                    uniform_linear(node_lstm_size + node_in[kind], first),
                    nn.ReLU(),
                    uniform_linear(first, second),
                    nn.ReLU(),
                    uniform_linear(second, width[kind]),
                )
                for kind in self.types
            }
        )

    def deferrable_cells(self) -> list[PeepholeLSTMCell]:
        """Not the torso-arm and torso-leg edge LSTMs: they run twice a step, for the
        torso's batch and for the limbs' (twice as many rows)."""
        shared = {id(self.edge_lstm[_name(e)]) for e in EDGE_TYPES if e[0] != e[1]}
        return [cell for cell in self.lstm_cells() if id(cell) not in shared]

    def columns(self, node: str) -> torch.Tensor:
        """Positions in the model's frame of a node's columns."""
        return getattr(self, f"_cols_{node}")

    def edge_input(self, node: str, edge: tuple[str, str], parts: dict[str, torch.Tensor]):
        """``node``'s input on its edge of type ``edge``, from each node's columns."""
        pairs = edge_inputs(node, edge)
        return sum(torch.cat([parts[a], parts[b]], dim=-1) for a, b in pairs)

    def initial_state(self, batch: int, like: torch.Tensor) -> dict[str, dict[str, Any]]:
        state = {}
        for kind, nodes in self.types.items():
            rows = batch * len(nodes)
            state[kind] = {
                _name(e): self.edge_lstm[_name(e)].zero_state(rows, like)
                for e in self.edges_of[kind]
            }
            state[kind]["node"] = self.node_lstm[kind].zero_state(rows, like)
        return state

    def step(self, frame: torch.Tensor, state: dict[str, dict[str, Any]]):
        outputs, state = self.step_nodes(frame, state)
        pieces = [outputs[node] for node in BODY_PARTS] + [frame[:, self._labels]]
        return torch.cat(pieces, dim=-1)[:, self._order], state

    def step_nodes(self, frame: torch.Tensor, state: dict[str, dict[str, Any]]):
        """One frame -> each node's prediction of its columns: every node type's nodes
        batched together (arms and legs are two rows of one batch), each type's edges
        then its node RNN."""
        parts = {node: frame[:, self.columns(node)] for node in NODE_TYPE}
        outputs, new_state = {}, {}
        for kind, nodes in self.types.items():
            own = torch.cat([parts[n] for n in nodes], dim=0)
            edges = [self.temporal[kind](own)]
            new_state[kind] = {}
            for edge in self.edges_of[kind]:
                name = _name(edge)
                features = torch.cat([self.edge_input(n, edge, parts) for n in nodes], dim=0)
                encoded = self.edge_fc[name](features)
                h, c = self.edge_lstm[name](encoded, state[kind][name])
                new_state[kind][name] = (h, c)
                edges.append(torch.cat([h, encoded], dim=-1))
            node_input = torch.cat(edges, dim=-1)
            h, c = self.node_lstm[kind](node_input, state[kind]["node"])
            new_state[kind]["node"] = (h, c)
            predicted = self.node_out[kind](torch.cat([h, node_input], dim=-1))
            outputs.update(zip(nodes, predicted.chunk(len(nodes), dim=0), strict=True))
        return outputs, new_state

    def type_losses(self, inputs: torch.Tensor, targets: torch.Tensor) -> list[torch.Tensor]:
        """Each node type's loss: its nodes' squared error summed over frames and columns,
        averaged over the batch and the type's nodes. The types' losses depend on disjoint
        parts of the computation (they share weights, not activations), so that each
        gradient costs only its own type's backward pass."""
        per_step = self.unroll(inputs, self.step_nodes)
        losses = []
        for nodes in self.types.values():
            errors = [
                squared_error(
                    torch.stack([o[n] for o in per_step], dim=1), targets[..., self.columns(n)]
                )
                for n in nodes
            ]
            losses.append(sum(errors) / len(nodes))
        return losses

    def training_loss(self, window: torch.Tensor) -> torch.Tensor:
        """The sum of the node types' losses; its gradient is the sum of theirs, each
        clipped to norm ``type_grad_clip`` on its own."""
        losses = self.type_losses(self.noisy(window[:, :-1]), window[:, 1:])
        total = sum(losses)
        if self.type_grad_clip is None or not total.requires_grad:
            return total
        params = [p for p in self.parameters() if p.requires_grad]
        summed = [torch.zeros_like(p) for p in params]
        for loss in losses:
            grads = torch.autograd.grad(loss, params, retain_graph=True, allow_unused=True)
            norm = torch.nn.utils.get_total_norm([g for g in grads if g is not None])
            scale = torch.where(norm >= self.type_grad_clip, self.type_grad_clip / norm, 1.0)
            for into, grad in zip(summed, grads, strict=True):
                if grad is not None:
                    into.add_(grad * scale)
        # the value of the total loss, with the clipped gradients as its gradient
        surrogate = sum((p * g).sum() for p, g in zip(params, summed, strict=True))
        return total.detach() + surrogate - surrogate.detach()


def _node_positions(raw_columns: Sequence[int]) -> dict[str, list[int]]:
    """For each node, the positions of its (non-constant) raw columns in the model's
    frame."""
    where = {raw: position for position, raw in enumerate(raw_columns)}
    positions = {node: [where[c] for c in cols if c in where] for node, cols in BODY_PARTS.items()}
    empty = [node for node, found in positions.items() if not found]
    if empty:
        raise ConfigError(f"S-RNN: the nodes {empty} have no non-constant columns in the data")
    return positions
