"""The parts `PyBulletRobot` composes, each a class that is handed its collaborators.

    House        the physical house: bodies, doors, people, the clock, what moves
    Body         the robot's own body: base pose, battery, the hand and what it holds
    Belief       names and places: the knowledge base, and where the robot believes objects are
    Planner      the occupancy grid and A* to where the robot may stand to act on a target
    Base         base motion: turn, drive, follow a path keeping clear; docking; pushing
    Arm          arm motion, grasp poses and the IK plans made for them
    Perception   the head camera and what it tells: detections, door states, the world state
    Jobs         the running skills (`btcbr.core.jobs`, shared with the tests' FakeRobot)

They are built in this order (a part only knows the ones above it) and rebuilt on every reset,
so a reset robot starts exactly like a new one. The skills (`btcbr.sim.skills`) are written
against these parts.
"""
