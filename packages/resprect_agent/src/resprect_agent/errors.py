"""Typed errors of the agent package, all under one base so callers can catch them together."""


class ResprectError(Exception):
    """Base of every error raised by resprect_agent."""


class ConfigError(ResprectError, ValueError):
    """A config file, preset or override that names an unknown key or holds a bad value."""


class UnknownMethodError(ResprectError, KeyError):
    """A method name that the registry does not hold."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class CheckpointError(ResprectError):
    """A checkpoint file that is missing, corrupt, truncated or of another format."""


class SpaceMismatchError(ResprectError):
    """A checkpoint whose observation or action space differs from the env's."""


class EnvSetupError(ResprectError):
    """The environment could not be made as asked (unknown id or object, unusable spaces)."""


class RunFolderError(ResprectError):
    """A folder given as a training run that lacks its config.json or metrics.csv."""


class GridError(ResprectError, ValueError):
    """A grid file with an unknown key, method or object, or resources no trial can have."""
