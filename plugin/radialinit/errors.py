"""The one exception type of the pipeline that a user can act on."""


class ReconstructionError(RuntimeError):
    """A failure the user can act on (bad input, too few matches, …); the CLI
    prints its message as a one-line reason."""
