"""What the benches and the tests share to drive the real services: a catalogue arm with
its task's demonstrations and a learned model (`arms`), service processes started and
cleaned up by process group (`procs`), and a lock-step stack watched over the bus
(`stack`). It lives in `bench` so that an installed `attractor bench` can import it."""
