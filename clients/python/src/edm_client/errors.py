"""The errors this package raises: one base class, one subclass per kind of failure."""


class EdmError(Exception):
    """Base class of every error of `edm_client`."""


class InvalidArgument(EdmError, ValueError):
    """A value given by the caller is not acceptable (the message names it)."""


class ConnectError(EdmError):
    """A topic, query or node of the pipeline could not be opened (iceoryx2's reason chained)."""


class PublishError(EdmError):
    """A sample could not be sent or its wake-up not delivered."""


class ReceiveError(EdmError):
    """Receiving a sample or waiting for a wake-up failed."""


class QueryError(EdmError):
    """A request-response query failed: no server, no answer in time, or a transport error."""


class ClosedError(EdmError):
    """The pipeline connection was already closed."""
