"""Typed errors of the env package, all under one base so callers can catch them together."""


class IcubGraspError(Exception):
    """Base of every error raised by icub_grasp_env."""


class ModelBuildError(IcubGraspError):
    """The robot or scene model could not be built or compiled."""


class UnknownObjectError(IcubGraspError, KeyError):
    """An object name that the library does not hold."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ObjectLibraryError(IcubGraspError):
    """The object library on disk is missing, corrupt or inconsistent."""


class PlanningError(IcubGraspError):
    """No grasp or no IK solution could be found within the retry budget."""


class InvalidArgumentError(IcubGraspError, ValueError):
    """A keyword argument of the env has an invalid value."""


class InvalidActionError(IcubGraspError, ValueError):
    """An action passed to step that is not finite or not of the action space's shape."""


class WeightsFileError(InvalidArgumentError):
    """A network weights file (VGN's) that is missing or holds other parameters."""
