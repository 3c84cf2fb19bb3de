"""A command killed with SIGTERM takes its worker processes with it."""
import os
import signal
import subprocess
import sys
import textwrap
import time

SCRIPT = textwrap.dedent("""
    import sys, time
    from vicdata.cli import exit_on_sigterm
    from vicdata.executor import Executor, run_tasks

    def nap(seconds):
        import os
        print("worker", os.getpid(), flush=True)
        time.sleep(seconds)

    if __name__ == "__main__":
        exit_on_sigterm()
        for _ in run_tasks(nap, [(60,), (60,)], Executor("local", 2)):
            pass
""")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:                                              # a zombie is gone for our purpose
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_sigterm_ends_the_command_and_its_pool_workers(tmp_path):
    script = tmp_path / "job.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    workers = [int(proc.stdout.readline().split()[1]) for _ in range(2)]
    assert all(_alive(w) for w in workers)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 128 + signal.SIGTERM
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers)
