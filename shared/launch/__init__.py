"""Starting services: the service list, a process supervisor, `up` and the demo, and the
stacks of one robot that the tests and the benches start the same way.

Each service runs as its own `attractor <service>` process in its own process group; the
supervisor streams their logs with a prefix (and keeps each one's whole log for the tests
and benches), waits for their liveliness tokens, reports a death loudly (and, with `up --restart
on-failure`, starts the service again after a back-off: `restart`, `keeper`) and stops
everything by pid.
"""
