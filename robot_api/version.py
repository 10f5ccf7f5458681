"""The contract's version: the path prefix and the ``v`` field of every envelope."""

API_VERSION = 1
PATH_PREFIX = f"/v{API_VERSION}"

__all__ = ["API_VERSION", "PATH_PREFIX"]
