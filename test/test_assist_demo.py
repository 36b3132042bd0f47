#!/usr/bin/python3
"""jk_assist live: launch/assist_demo.launch on a private master.

Usage: /usr/bin/python3 test/test_assist_demo.py DEVEL SOURCE_DIR [--junit OUT.xml]
(run with DEVEL/env.sh: roslaunch must find joint_kinetics).

- the closed loop: two 6.6 s runs (gain 0 and 0.3, the adapting human),
  compared by scripts/assist_figures.py --check 0.03: the human's ankle
  moment rms at gain 0.3 within 0.03 (the tolerance of test_assist_loop,
  which derives it) of gain 0's times 1 / 1.3, or, when the loaded machine
  stopped the assist for a fraction of the samples, times the share that
  fraction leaves (assist_figures.py says how);
- a stale input: the simulator is stopped (SIGSTOP) for 0.3 s, three times;
  the first zero device_command of each pause must reach the recorder within
  assist_watchdog (20 ms) of the last command before it (the assist's last
  sample, from which its watchdog runs), plus 10 ms for the timers of this
  shared 2-core machine: the median of the three, and each within two
  watchdogs plus 10 ms (a hold-up of the machine); the assist must come back
  after each;
- refusals: device joints the URDF lacks, no device source, exit status 1
  with one line naming the parameter.
"""
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_jk_analyze as base  # noqa: E402  (runner)

WATCHDOG = 0.02  # s, config/assist_leg3.yaml
SLACK = 0.01     # s, timers on a loaded machine
PAUSES = 3       # of the simulator, 0.3 s each


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class AssistDemo(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="assist_demo.")
        cls.env = dict(os.environ, ROS_HOME=cls.tmp, ROS_LOG_DIR=cls.tmp, ROS_IP="127.0.0.1",
                       PATH="/usr/bin:" + os.environ.get("PATH", ""))
        cls.env.pop("ROS_HOSTNAME", None)
        cls.port = free_port()
        cls.env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % cls.port
        cls.core = subprocess.Popen(["roscore", "-p", str(cls.port)], env=cls.env, start_new_session=True,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if subprocess.run(["rosparam", "list"], env=cls.env, capture_output=True, timeout=10).returncode == 0:
                break
            time.sleep(0.2)
        else:
            raise RuntimeError("roscore on port %d did not start" % cls.port)

    @classmethod
    def tearDownClass(cls):
        os.killpg(cls.core.pid, signal.SIGINT)
        try:
            cls.core.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(cls.core.pid, signal.SIGKILL)
            cls.core.wait()

    def launch(self, bag, *args, during=None):
        """assist_demo.launch with args, recording to bag; during(popen) runs while it does."""
        cmd = ["roslaunch", "joint_kinetics", "assist_demo.launch", "record:=" + bag] + list(args)
        log = open(bag + ".log", "w")
        p = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        if during:
            during(p)
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGINT)
            p.wait()
            self.fail("assist_demo.launch did not end: " + " ".join(args))
        log.close()
        return open(bag + ".log").read()

    # the reduction is a property of the loop's timing (its delay sets how
    # well the estimate follows the human), which AddressSanitizer stretches:
    # seen 0.840 instead of ~0.78 beside other tests; test_assist_loop checks
    # the reduction in process, deterministic, under the sanitizers too
    @unittest.skipIf(os.environ.get("JK_SANITIZED") == "1", "timing-dependent, not under the sanitizers")
    def test_gain_lowers_the_humans_ankle_moment(self):
        g0, g3 = os.path.join(self.tmp, "g0.bag"), os.path.join(self.tmp, "g3.bag")
        self.launch(g0, "gain:=0", "duration:=6.6")
        self.launch(g3, "gain:=0.3", "duration:=6.6")
        r = subprocess.run(["/usr/bin/python3", os.path.join(base.SRC, "scripts", "assist_figures.py"), g0, g3,
                            "--gain", "0.3", "--check", "0.03"], capture_output=True, text=True)
        print(r.stdout)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_stale_input_stops_the_device_within_the_watchdog(self):
        bag = os.path.join(self.tmp, "stale.bag")

        def pause_simulator(p):
            pid = None
            for _ in range(100):
                info = subprocess.run(["rosnode", "info", "/jk_simulator"], env=self.env, capture_output=True,
                                      text=True).stdout
                m = re.search(r"Pid: (\d+)", info)
                if m:
                    pid = int(m.group(1))
                    break
                time.sleep(0.1)
            self.assertIsNotNone(pid, "no /jk_simulator")
            time.sleep(3.0)  # 1 s start delay, then 2 s of walking
            for _ in range(PAUSES):
                os.kill(pid, signal.SIGSTOP)
                time.sleep(0.3)
                os.kill(pid, signal.SIGCONT)
                time.sleep(0.7)

        log = self.launch(bag, "gain:=0.3", "duration:=6", during=pause_simulator)
        states, commands = [], []
        with rosbag.Bag(bag) as b:
            for topic, msg, t in b.read_messages(topics=["joint_states", "device_command", "/joint_states",
                                                          "/device_command"]):
                (states if topic.endswith("joint_states") else commands).append((t.to_sec(), msg))
        gaps = [(a[0], b[0]) for a, b in zip(states, states[1:]) if b[0] - a[0] > 0.2]
        self.assertEqual(len(gaps), PAUSES, "expected %d pauses in joint_states, got %s" % (PAUSES, gaps))
        held = []
        for last, resume in gaps:
            zero = [t for t, m in commands if last < t < resume and all(e == 0.0 for e in m.effort)]
            self.assertTrue(zero, "no zero device_command while the simulator was stopped at %.3f" % last)
            # the watchdog runs from the assist's last sample, whose command
            # is the last one before the zero: both pass jk_assist ->
            # recorder, so the recorder's own delay cancels (from the last
            # joint state, the simulator -> jk_assist leg would add to it)
            previous = max(t for t, m in commands if t < zero[0])
            held.append(zero[0] - previous)
            after = [t for t, m in commands if t > resume and any(e != 0.0 for e in m.effort)]
            self.assertTrue(after, "the assist did not come back after the pause at %.3f" % last)
        print("stale: first zero device_command %s ms after the last command (assist_watchdog %g s)"
              % (", ".join("%.1f" % (1e3 * h) for h in held), WATCHDOG))
        # one hold-up of the shared machine may delay one pause's zero (seen
        # once under AddressSanitizer: 33 ms); a tick or a stop that is late
        # by design delays all of them
        self.assertLessEqual(sorted(held)[PAUSES // 2], WATCHDOG + SLACK)
        self.assertLessEqual(max(held), 2 * WATCHDOG + SLACK)
        nonzero_before = [t for t, m in commands if t <= gaps[0][0] and any(e != 0.0 for e in m.effort)]
        self.assertTrue(nonzero_before, "the assist was not on before the first pause")
        self.assertIn("assist stopped, command 0: no biological moment for", log)

    def refused(self, *params):
        """jk_assist with config/demo_leg3.yaml, assist_leg3.yaml and params: its output."""
        launch = os.path.join(self.tmp, "refused.launch")
        extra = "".join('<param name="%s" value="%s"/>' % p for p in params if not p[1].startswith("["))
        extra += "".join('<rosparam param="%s">%s</rosparam>' % p for p in params if p[1].startswith("["))
        with open(launch, "w") as f:
            f.write('<launch><param name="robot_description" textfile="$(find joint_kinetics)/urdf/leg3.urdf"/>'
                    '<node name="jk_assist" pkg="joint_kinetics" type="jk_assist" required="true">'
                    '<rosparam command="load" file="$(find joint_kinetics)/config/demo_leg3.yaml"/>'
                    '<rosparam command="load" file="$(find joint_kinetics)/config/assist_leg3.yaml"/>'
                    + extra + '</node></launch>')
        r = subprocess.run(["roslaunch", "--screen", launch], env=self.env, capture_output=True, text=True,
                           timeout=60)
        return r.stdout + r.stderr

    def test_refuses_device_joints_the_urdf_lacks(self):
        out = self.refused(("device_joints", "[knee_joint, ankle]"))
        self.assertIn("jk_assist: device_joints: 'ankle' is not a moving joint of the URDF", out)
        self.assertIn("exit code 1", out)

    def test_refuses_without_the_devices_torque(self):
        out = self.refused(("device_source", "none"))
        self.assertIn("jk_assist: /jk_assist/device_source: none; jk_assist needs the torque the device applies",
                      out)
        self.assertIn("exit code 1", out)


if __name__ == "__main__":
    sys.exit(base.main(__name__))
