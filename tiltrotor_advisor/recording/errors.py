"""The one error of the recording layer: a bag that cannot be created, written, recovered or read."""


class BagError(RuntimeError):
    """A bag cannot be created, written, recovered or analysed; the message names the path and the cause."""


class BagWriteError(BagError):
    """Writing failed while recording: recording stopped, the finished chunks are kept."""
