"""How fast the PyBullet house runs a scripted fetch episode, against stepping physics always.

The episode: find the can by camera from the dock (far field), plan and drive to the kitchen
table, look again (near field), plan the arm, preshape, grasp, plan and drive to the user, hand it
over politely. Ours skips physics steps while nothing dynamic can move; the baseline is the same
episode with all 24 physics steps run every tick. Both are measured here, in this run.

    python bench/sim.py [--repeat N]

Prints sim-seconds per wall-second (goal >= 20x), camera ms per image and physics steps per
second. Last line: one JSON object (real_time_factor, baseline_real_time_factor, speedup, ...).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from btcbr.core.robot import State
from btcbr.sim import PyBulletRobot
from btcbr.sim.pb import p

EPISODE = (
    ("locate_kb", {"target": "coke"}),
    ("look", {"target": "coke", "field": "far"}),
    ("plan_path", {"target": "coke"}),
    ("follow_path", {}),
    ("look", {"target": "coke", "field": "near"}),
    ("grasp_type", {"object": "coke"}),
    ("arm_plan", {"object": "coke", "grasp": "cylinder"}),
    ("preshape", {"object": "coke", "grasp": "cylinder"}),
    ("grasp", {"object": "coke", "grasp": "cylinder"}),
    ("verify_grasp", {}),
    ("plan_path", {"target": "user"}),
    ("follow_path", {}),
    ("handover", {"person": "user", "manner": "politely"}),
)


def episode(robot: PyBulletRobot) -> dict[str, float]:
    """Run the fetch once from a reset house; the figures of that run."""
    robot.reset(seed=0)
    before = dict(robot.stats)
    t0 = time.perf_counter()
    path = None
    for skill, params in EPISODE:
        if skill == "follow_path":
            params = {"path": path}
        h = robot.start(skill, **params)
        while robot.poll(h).state is State.RUNNING:
            robot.advance()
        status = robot.poll(h)
        if status.state is not State.SUCCESS:
            raise SystemExit(f"episode failed at {skill}: {status.reason} ({status.detail})")
        if skill == "plan_path":
            path = status.result["path"]
    wall = time.perf_counter() - t0
    images = robot.stats["camera_images"] - before["camera_images"]
    return {
        "sim_seconds": robot.time,
        "wall_seconds": wall,
        "real_time_factor": robot.time / wall,
        "camera_images": images,
        "camera_ms": 1000 * (robot.stats["camera_seconds"] - before["camera_seconds"]) / images,
        "physics_steps": robot.stats["physics_steps"] - before["physics_steps"],
    }


def raw_steps_per_second(robot: PyBulletRobot, steps: int = 2400) -> float:
    """stepSimulation alone in the full house (capacity, not what the episode needs)."""
    t0 = time.perf_counter()
    for _ in range(steps):
        p.stepSimulation(physicsClientId=robot.client)
    return steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="episodes per variant (median)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    robot = PyBulletRobot(seed=0)
    build = time.perf_counter() - t0
    ours = [episode(robot) for _ in range(args.repeat)]
    robot.always_step = True
    base = [episode(robot) for _ in range(args.repeat)]
    robot.always_step = False
    robot.reset(seed=0)
    steps_per_s = raw_steps_per_second(robot)
    robot.close()

    def med(runs: list[dict[str, float]], key: str) -> float:
        return statistics.median(r[key] for r in runs)

    rtf, rtf_base = med(ours, "real_time_factor"), med(base, "real_time_factor")
    print(f"scene build            {build * 1000:8.1f} ms")
    print(f"episode                {med(ours, 'sim_seconds'):8.1f} sim-s in "
          f"{med(ours, 'wall_seconds'):.3f} wall-s")
    print(f"real-time factor       {rtf:8.1f} x   (goal >= 20 x)")
    print(f"baseline (always step) {rtf_base:8.1f} x   -> skipping idle physics is "
          f"{rtf / rtf_base:.2f} x faster")
    print(f"camera                 {med(ours, 'camera_ms'):8.1f} ms per 160x120 image "
          f"({int(med(ours, 'camera_images'))} images)")
    print(f"physics steps run      {int(med(ours, 'physics_steps')):8d} of "
          f"{int(med(base, 'physics_steps'))} (baseline)")
    print(f"physics capacity       {steps_per_s:8.0f} steps/s "
          f"({steps_per_s / 240:.1f} x real time if every step ran)")
    print(json.dumps({
        "real_time_factor": round(rtf, 2),
        "baseline_real_time_factor": round(rtf_base, 2),
        "speedup": round(rtf / rtf_base, 3),
        "goal_real_time_factor": 20,
        "episode_sim_seconds": round(med(ours, "sim_seconds"), 2),
        "episode_wall_seconds": round(med(ours, "wall_seconds"), 4),
        "camera_ms_per_image": round(med(ours, "camera_ms"), 2),
        "physics_steps_per_second": round(steps_per_s, 1),
        "physics_steps_in_episode": int(med(ours, "physics_steps")),
        "scene_build_ms": round(build * 1000, 1),
    }))


if __name__ == "__main__":
    main()
