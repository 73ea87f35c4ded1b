"""Gymnasium: ``pgoa_drake/AuvAvoid-v0`` (:class:`~pgoa_drake.gym.env.AuvAvoidEnv`), registered on import.

``pip install -e '.[gym]'``, then::

    import gymnasium, pgoa_drake.gym
    env = gymnasium.make("pgoa_drake/AuvAvoid-v0", kind="dense")
    observation, info = env.reset(seed=1001)
"""

import gymnasium

ENV_ID = "pgoa_drake/AuvAvoid-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="pgoa_drake.gym.env:AuvAvoidEnv")
