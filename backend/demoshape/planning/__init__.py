"""Planning: the gymnasium env of the MDP and the planners (natural, greedy, exact, ppo).

The package itself loads nothing: the env is registered under :data:`ENV_ID` by
:mod:`demoshape.planning.env` when it is imported, so that the server and the command, which
use the exact planners only, start without gymnasium. The price: ``gymnasium.make(ENV_ID)``
finds the env only once :mod:`demoshape.planning.env` has been imported.
"""

ENV_ID = "demoshape/ActiveCollection-v0"
