"""Exceptions of the training room (export, tiny models, training, serving)."""


class TrainError(Exception):
    """Base class for errors raised by :mod:`waa.train`."""


class ExportError(TrainError):
    """Traces could not be turned into a dataset (the message names the folder and the cause)."""


class TinyModelError(TrainError):
    """A tiny model could not be built (unknown family, missing torchvision, ...)."""


class TrainConfigError(TrainError):
    """A training configuration or its inputs are invalid (bad value, missing dataset or model)."""


class ServeError(TrainError):
    """A local OpenAI-compatible server could not be started or did not answer."""


class ReviewError(TrainError):
    """A review of recovery segments could not be read or applied (unknown segment, bad decisions file)."""
