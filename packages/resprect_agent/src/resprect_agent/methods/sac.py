"""``sac``: Soft Actor-Critic from scratch (everything as in ``Method``)."""

from resprect_agent.methods.base import Method


class SACMethod(Method):
    """SAC from scratch on the object."""

    name = "sac"
