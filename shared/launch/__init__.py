"""Starting the whole stack: the service list, a process supervisor, `up` and the demo.

Each service runs as its own `attractor <service>` process in its own process group; the
supervisor streams their logs with a prefix, waits for their liveliness tokens, reports a
death loudly and stops everything by pid.
"""
