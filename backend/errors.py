"""The backend's errors, mapped to HTTP answers at the route boundary.

BackendError
├── UnknownRobot        404: no robot with that id is configured
└── RobotUnreachable    502: the robot did not answer (network, timeout, 5xx)
"""

__all__ = ["BackendError", "RobotUnreachable", "UnknownRobot"]


class BackendError(Exception):
    """Base of the backend's own errors."""


class UnknownRobot(BackendError, LookupError):
    def __init__(self, robot_id: str) -> None:
        super().__init__(f"no robot {robot_id!r} is configured")
        self.robot_id = robot_id


class RobotUnreachable(BackendError, ConnectionError):
    def __init__(self, robot_id: str, why: str) -> None:
        super().__init__(f"robot {robot_id} unreachable: {why}")
        self.robot_id = robot_id
