"""Planning: the gymnasium env of the MDP and the planners (natural, greedy, exact, ppo)."""

import gymnasium

ENV_ID = "demoshape/ActiveCollection-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="demoshape.planning.env:ActiveCollectionEnv")
