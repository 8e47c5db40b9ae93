"""Where the simulator's truth meets execution: wiring an episode, judging it.

:mod:`iras.harness.judge` judges a plan's goal conditions against the simulated cell's own
world state (:func:`~iras.harness.judge.judge_goal`).
"""
