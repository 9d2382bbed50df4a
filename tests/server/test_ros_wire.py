"""The ROS 2 service on the wire, byte for byte (docs/ros2.md). ROS 2 is not installable
here, so the test is the other side: it encodes requests and decodes responses itself,
following rmw_cyclonedds's conventions for a ROS 2 service, not snapplan's generated code:

* topics rq/<service>Request and rr/<service>Reply, types
  snapplan_msgs::srv::dds_::PlanTrajectory_Request_ and _Response_;
* plain little-endian CDR (XCDR1): encapsulation 00 01, options 00 00 plus the count of
  trailing padding bytes; each primitive aligned to its size (at most 8) from the first byte
  after the encapsulation; a string as a uint32 length counting its NUL, its bytes and the
  NUL; a sequence as a uint32 count then its elements; a bool as one byte;
* the request header first (uint64 client writer id, int64 sequence number), then the
  .srv fields in order; the response starts with the request's header, echoed.

ros_wire_peer moves the bytes to and from a real snapplan-server. The test checks that what
goes on the wire for a request equals this encoding, and that the names discovery carries are
ROS 2's. It then decodes each response with this decoder alone and checks its fields: the plan
against `snapplan plan` of the same file, bit for bit, and an invalid problem's errors with their
JSON paths.

    test_ros_wire.py SERVER SNAPPLAN ROS_WIRE_PEER EXAMPLE
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest

SERVER, SNAPPLAN, PEER, EXAMPLE = sys.argv[1:5]
DOMAIN = "227"  # distinct from the other service tests (tests/CMakeLists.txt)
SERVICE = "snapplan/plan"
GUID = 0x0123456789ABCDEF


class Cdr:
    """A little-endian plain-CDR writer, alignment counted from the body's first byte."""

    def __init__(self):
        self.body = bytearray()

    def align(self, size):
        self.body += bytes(-len(self.body) % size)

    def put(self, fmt, value):
        self.align(struct.calcsize(fmt))
        self.body += struct.pack("<" + fmt, value)

    def string(self, text):
        data = text.encode() + b"\0"
        self.put("I", len(data))
        self.body += data

    def serialized(self):
        padding = -len(self.body) % 4
        return bytes([0x00, 0x01, 0x00, padding]) + bytes(self.body) + bytes(padding)


class CdrReader:
    def __init__(self, data):
        assert data[0:2] == b"\x00\x01", f"not little-endian plain CDR: {data[0:4].hex()}"
        self.padding = data[3] & 3
        self.body = data[4:len(data) - self.padding]
        self.at = 0

    def get(self, fmt):
        size = struct.calcsize(fmt)
        self.at += -self.at % size
        (value,) = struct.unpack_from("<" + fmt, self.body, self.at)
        self.at += size
        return value

    def string(self):
        length = self.get("I")
        data = self.body[self.at:self.at + length]
        self.at += length
        assert data.endswith(b"\0"), "a string without its NUL"
        return data[:-1].decode()


def request(sequence, problem_json, deadline_s=0.0, skip_feasibility=False, require_feasible=False):
    cdr = Cdr()
    cdr.put("Q", GUID)
    cdr.put("q", sequence)
    cdr.string(problem_json)
    cdr.put("d", deadline_s)
    cdr.put("B", int(skip_feasibility))
    cdr.put("B", int(require_feasible))
    return cdr.serialized()


def response(data):
    cdr = CdrReader(data)
    fields = {"client_guid": cdr.get("Q"), "sequence_number": cdr.get("q"), "status": cdr.get("i"),
              "status_name": cdr.string(), "message": cdr.string()}
    fields["errors"] = [cdr.string() for _ in range(cdr.get("I"))]
    fields["plan_json"] = cdr.string()
    fields["cost"] = cdr.get("d")
    assert cdr.at == len(cdr.body), f"{len(cdr.body) - cdr.at} bytes left after the last field"
    return fields


class RosWire(unittest.TestCase):
    def test_requests_and_responses_follow_rmw_cyclonedds(self):
        with open(EXAMPLE) as f:
            problem = json.load(f)
        bad = json.loads(json.dumps(problem))
        bad["vehicles"][0]["keyframes"][1]["t"] = -1.0  # before the first keyframe
        requests = [request(1, json.dumps(problem)), request(2, json.dumps(bad), deadline_s=5.0, require_feasible=True)]
        with tempfile.TemporaryDirectory() as work:
            log_path = os.path.join(work, "server.log")
            with open(log_path, "w") as log:
                server = subprocess.Popen([SERVER, "--domain", DOMAIN, "--server-id", "ros-wire", "--workers", "1"],
                                          stderr=log)
            try:
                peer = subprocess.run([PEER, DOMAIN, SERVICE, str(len(requests))],
                                      input="".join(r.hex() + "\n" for r in requests),
                                      capture_output=True, text=True, timeout=90)
                self.assertEqual(peer.returncode, 0, peer.stdout + peer.stderr)
                offline = os.path.join(work, "offline.json")
                subprocess.run([SNAPPLAN, "plan", EXAMPLE, "-o", offline], check=True, capture_output=True)
                # Our own topics are served beside the ROS 2 ones.
                call = subprocess.run([SNAPPLAN, "call", EXAMPLE, "--domain", DOMAIN, "-o", os.path.join(work, "c.json")],
                                      capture_output=True, text=True, timeout=60)
                self.assertEqual(call.returncode, 0, call.stdout + call.stderr)
            finally:
                server.terminate()
                server.wait(timeout=10)
            with open(log_path) as log:
                server_log = log.read()
            with open(offline) as f:
                offline_plan = json.load(f)

        lines = peer.stdout.splitlines()
        self.assertIn(f"request-topic rq/{SERVICE}Request snapplan_msgs::srv::dds_::PlanTrajectory_Request_", lines)
        self.assertIn(f"reply-topic rr/{SERVICE}Reply snapplan_msgs::srv::dds_::PlanTrajectory_Response_", lines)
        sent = [bytes.fromhex(line.split()[1]) for line in lines if line.startswith("sent ")]
        self.assertEqual(sent, requests)  # the wire bytes are the independent encoding
        replies = [response(bytes.fromhex(line.split()[1])) for line in lines if line.startswith("reply ")]
        by_sequence = {r["sequence_number"]: r for r in replies}
        self.assertEqual(sorted(by_sequence), [1, 2])
        for r in replies:
            self.assertEqual(r["client_guid"], GUID)  # the header, echoed

        planned = by_sequence[1]
        self.assertEqual((planned["status"], planned["status_name"], planned["errors"]), (1, "optimal", []))
        plan = json.loads(planned["plan_json"])
        self.assertEqual(plan["status"], "optimal")
        self.assertEqual(planned["cost"], offline_plan["cost"])
        self.assertEqual([v["segments"] for v in plan["vehicles"]], [v["segments"] for v in offline_plan["vehicles"]])

        invalid = by_sequence[2]
        self.assertEqual((invalid["status"], invalid["status_name"], invalid["plan_json"]), (2, "invalid", ""))
        self.assertTrue(invalid["errors"], invalid)
        self.assertTrue(invalid["errors"][0].startswith("vehicles[0].keyframes[1].t: "), invalid["errors"])

        self.assertIn("request 1 from ros/0123456789abcdef: ", server_log)
        self.assertIn("request 2 from ros/0123456789abcdef: ", server_log)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
