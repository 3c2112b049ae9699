"""The main job: a simulated Franka Panda takes over a skill from a prompt (headless).

    python -m experiments.takeover                    # passive takeover of the treble clef
    python -m experiments.takeover scenario=active    # drag, release, classify, complete
    python -m experiments.takeover sim.gui=true       # PyBullet window with live ink

Writes metrics.json, takeover.png (and takeover.gif with video=true) and the resolved
config (config.yaml) into the Hydra run directory.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf


def _jsonable(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    return v


@hydra.main(config_path="../conf", config_name="takeover", version_base=None)
def main(cfg: DictConfig) -> float | None:
    from p2a.sim.render import Video, board_png
    from p2a.sim.scenarios import run_active, run_passive

    out = Path(HydraConfig.get().runtime.output_dir)
    OmegaConf.save(cfg, out / "config.yaml", resolve=True)
    scenario = OmegaConf.to_container(cfg.scenario, resolve=True)
    sim = OmegaConf.to_container(cfg.sim, resolve=True)
    model = OmegaConf.to_container(cfg.model, resolve=True) if OmegaConf.is_config(cfg.model) \
        else cfg.model
    name = scenario.pop("name", "passive")
    runners = {"passive": run_passive, "active": run_active}
    if name not in runners:
        print(f"error: unknown scenario {name!r} (choose passive or active)", file=sys.stderr)
        sys.exit(2)
    video = Video(cfg.video_every, cfg.video_size) if cfg.video else None
    try:
        result = runners[name](scenario, sim=sim, model=model, frame_hook=video)
    except (ValueError, TypeError, FileNotFoundError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    metrics = _jsonable(result.metrics)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    board_png(out / cfg.picture, result)
    if video is not None and video.frames:
        video.save(out / cfg.video_file)
    m = metrics

    def f(k, fmt="{:.2f}"):
        return "n/a" if m.get(k) is None else fmt.format(m[k])

    line = (f"{name}: ink_error {f('ink_error_mm')} mm | tracking {f('tracking_rms_mm')} mm RMS"
            f" | takeover {f('takeover_latency_ms', '{:.0f}')} ms | RTF "
            f"{f('real_time_factor', '{:.1f}')} | torque {f('max_torque_ratio')} of limit"
            f" | stop: {m['stop_reason']}")
    if "skill" in m:
        line += " | skill " + m["skill"] + " " + json.dumps(
            {k: round(v, 3) for k, v in m["probabilities"].items()})
    print(line)
    if result.message:
        print(result.message)
    print(f"outputs: {out}")
    return m.get("ink_error_mm")


if __name__ == "__main__":
    main()
