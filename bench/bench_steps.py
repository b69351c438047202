"""What the case-by-case bench suites share (bench/robustness.py, bench/withheld_effects.py)."""
import subprocess


def wait_or_stop(cmd, log, timeout, grace):
    """Runs cmd with its output into the open file `log`; past `timeout` seconds it gets SIGTERM
    (track and diagnose then write what they have and exit 130) and `grace` seconds more before it
    is killed. Returns the exit code, or "timeout"."""
    p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    try:
        return p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.terminate()
        try:
            p.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        return "timeout"
