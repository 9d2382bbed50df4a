"""A client older than today's PlanRequest, with real processes: a snapplan-server, the
older client (older_client.cpp, whose request has only the first five members), then
`snapplan call`. The server answers the short request (invalid: it has no vehicles) and goes
on serving. Before the types inside PlanRequest were @final, Cyclone DDS 0.10 aborted the
server while reading such a request (docs/fuzzing.md).

    test_older_client.py SERVER OLDER_CLIENT SNAPPLAN EXAMPLE
"""
import subprocess
import sys
import tempfile
import time
import unittest

SERVER, OLDER_CLIENT, SNAPPLAN, EXAMPLE = sys.argv[1:5]
DOMAIN = "225"


class OlderClient(unittest.TestCase):
    def test_a_short_request_is_answered_and_the_server_goes_on(self):
        with tempfile.TemporaryFile(mode="w+") as log:
            server = subprocess.Popen([SERVER, "--domain", DOMAIN, "--server-id", "older-test", "--workers", "1"],
                                      stderr=log)
            try:
                time.sleep(0.5)
                older = subprocess.run([OLDER_CLIENT, DOMAIN], capture_output=True, text=True, timeout=30)
                self.assertEqual(older.returncode, 0, older.stderr)
                with tempfile.NamedTemporaryFile(suffix=".json") as plan:
                    call = subprocess.run([SNAPPLAN, "call", EXAMPLE, "--domain", DOMAIN, "-o", plan.name],
                                          capture_output=True, text=True, timeout=60)
                self.assertEqual(call.returncode, 0, call.stdout + call.stderr)
                self.assertIsNone(server.poll(), "the server died")
            finally:
                server.terminate()
                server.wait(timeout=10)
            log.seek(0)
            lines = [line for line in log.read().splitlines() if "request older-1 from older-client" in line]
            self.assertEqual(len(lines), 1, "the short request was not answered once")
            self.assertIn("status invalid", lines[0])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
