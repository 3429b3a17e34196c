"""Train a forecaster, evaluating it on the official protocol as it learns.

    python -m motionlab.train model=residual data=multi_action              # Residual sup. (MA)
    python -m motionlab.train model=residual data=multi_action_unsup        # Residual unsup. (MA)
    python -m motionlab.train weights=untied                                # Untied (MA)
    python -m motionlab.train data=single_action data.action=walking optim=single_action
    python -m motionlab.train model=seq2seq horizon=1s data=single_action optim=single_action
    python -m motionlab.train loss=supervised data=single_action optim=single_action  # zero noise
    python -m motionlab.train data=synthetic trainer.max_steps=300          # no dataset needed
    python -m motionlab.train ckpt_path=outputs/train/.../checkpoints/last.ckpt   # resume

Runs go to outputs/train/<date>/<time>/: TensorBoard logs (`tensorboard --logdir outputs`),
checkpoints (one per evaluation, plus last.ckpt), and results.json of the checkpoint
`select=` names (the final one unless the run holds S11 out).
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from motionlab.config.friendly import friendly_errors
from motionlab.config.overrides import hydra_command
from motionlab.config.training_run import run_and_record


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@friendly_errors
def main(cfg: DictConfig) -> None:
    run_and_record(cfg)


if __name__ == "__main__":
    hydra_command(main, "train")
