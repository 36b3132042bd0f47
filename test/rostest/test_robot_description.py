#!/usr/bin/python3
"""rostest case c, robot_description (rostest_robot_description.test).

The node must exit with status 1 and a ROS_FATAL naming robot_description
when the URDF parameter is empty, missing or not a URDF. It is started here
directly, once per case, against the master rostest started on a private
port (a required <node> could only say that it died, not how). Each case runs
the node in its own namespace, and no /robot_description exists, so the
node's lookup (its namespace, then searchParam upwards) finds exactly the
case's value.
"""
import subprocess
import unittest

import rosgraph
import roslib.packages
import rosunit

NODE = roslib.packages.find_node("joint_kinetics", "joint_kinetics_node")
TIMEOUT = 15.0  # s; the node must not wait for the parameter to appear


class RobotDescription(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        master = rosgraph.Master("/test_robot_description")
        assert not master.hasParam("/robot_description")
        master.setParam("/jk_empty/robot_description", "")
        # a joint without its child and the closing tags
        master.setParam("/jk_invalid/robot_description",
                        "<robot name='broken'><link name='a'/><joint name='j' type='revolute'>"
                        "<parent link='a'/>")

    def run_node(self, ns):
        self.assertTrue(NODE, "joint_kinetics_node not found")
        try:
            p = subprocess.run([NODE[0], "__ns:=" + ns, "__name:=joint_kinetics"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True, timeout=TIMEOUT)
        except subprocess.TimeoutExpired as e:
            self.fail("node in %s still running after %g s; output:\n%s" % (ns, TIMEOUT, e.output))
        return p.returncode, p.stdout

    def check(self, ns, words):
        rc, out = self.run_node(ns)
        self.assertEqual(rc, 1, "exit status %d, output:\n%s" % (rc, out))
        for w in ["FATAL", "robot_description"] + words:
            self.assertIn(w, out, "the message must say %r; output:\n%s" % (w, out))
        print("%s: %s" % (ns, " | ".join(l for l in out.splitlines() if "FATAL" in l)))

    def test_empty(self):
        self.check("/jk_empty", ["empty"])

    def test_missing(self):
        self.check("/jk_missing", ["not set"])

    def test_invalid(self):
        self.check("/jk_invalid", ["URDF"])


if __name__ == "__main__":
    rosunit.unitrun("joint_kinetics", "robot_description", RobotDescription)
