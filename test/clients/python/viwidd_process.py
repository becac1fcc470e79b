"""A viwidd child process for the Python client tests: started with given
arguments, its output in <dir>/viwidd.log, stopped with SIGTERM."""
import os
import signal
import subprocess
import time

import viwid


class Viwidd:
    def __init__(self, viwidd, directory, args):
        self._log_path = os.path.join(directory, "viwidd.log")
        self._log = open(self._log_path, "w")
        self.proc = subprocess.Popen([viwidd] + list(args), stdout=self._log,
                                     stderr=subprocess.STDOUT)

    def wait_ready(self, probe, timeout_s=15):
        """Calls probe() (a bounded control request) until it stops raising
        viwid.ControlError; RuntimeError with the log if the daemon dies or
        never answers."""
        deadline = time.time() + timeout_s
        while True:
            try:
                probe()
                return
            except viwid.ControlError:
                if time.time() > deadline or not self.running():
                    raise RuntimeError("viwidd did not come up: " + self.log())

    def running(self):
        return self.proc.poll() is None

    def log(self):
        self._log.flush()
        with open(self._log_path) as f:
            return f.read()

    def stop(self):
        if self.running():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
