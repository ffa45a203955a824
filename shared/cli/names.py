"""The names flags take, checked when the command line is read, the known ones listed in
the message: robots, tasks, the services of a stack, the names services are alive under.
Each list is imported only when a value is read (`values.known`)."""

from __future__ import annotations

from shared.cli.values import known, known_list

ROBOT = known("robot", "shared.robots.catalogue:robot_names")
ROBOTS = known_list("robot", "shared.robots.catalogue:robot_names")  # a,b,c
TASK = known("task", "shared.robots.tasks:task_names")
STACK_SERVICES = known_list("service", "shared.launch.services:service_names")
ALIVE_SERVICE = known("service", "shared.launch.services:alive_names")
