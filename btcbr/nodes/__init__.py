"""The atomic-action leaves: one py_trees behaviour per taxonomy action, talking to a `Robot`.

- `base` / `skill`: `ActionNode` (every leaf) and `SkillNode` (start a skill, poll, record);
- `movement`, `grasping`, `interaction`, `vision`: the leaves, by taxonomy category;
- `registry`: action name -> leaf class (`create(step, subtask)`), what the compiler uses;
- `blackboard`: the shared keys (the tests' `FakeRobot` and `Rig` live in `tests/fakes/`).
"""
