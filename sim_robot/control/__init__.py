"""The motion stack (paper section 3): deployable on the real robot.

Imports only numpy, scipy.sparse and osqp; sees the robot only through
:class:`~sim_robot.control.interfaces.Measurements` and acts only through
:class:`~sim_robot.control.interfaces.MotionCommand`.
"""
