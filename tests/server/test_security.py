"""DDS Security with real processes (docs/security.md). scripts/make-security.sh makes a test
CA with identities server, alice and bob (clients) and eve (an observer: ServerStatus only),
and a second CA with mallory (a client of another authority). A snapplan-server runs with the
server identity. Then:

* alice (--security) and bob (CYCLONEDDS_URI, the standard route) plan;
* a client without security, and mallory, see no server (they are never authenticated);
* eve's permissions do not allow the request topic: her client is refused, naming it;
* alice cannot speak for bob (a client id in bob's partition is refused);
* replies reach only the client that asked: while alice plans, bob's reader in his own
  partition reads none, bob cannot open a reader in alice's partition, an unsecured reader
  reads none; alice's own reader does read them (so the watcher can see replies at all).

    test_security.py SERVER SNAPPLAN REPLY_WATCHER MAKE_SECURITY EXAMPLE
"""
import os
import subprocess
import sys
import tempfile
import time
import unittest

SERVER, SNAPPLAN, WATCHER, MAKE_SECURITY, EXAMPLE = sys.argv[1:6]
DOMAIN = "226"  # distinct from the other service tests (tests/CMakeLists.txt)
CALLS = 3


def call(*options, env=None, timeout_s=20):
    """`snapplan call EXAMPLE` with the options; (exit code, stdout + stderr)."""
    with tempfile.NamedTemporaryFile(suffix=".json") as plan:
        done = subprocess.run([SNAPPLAN, "call", EXAMPLE, "--domain", DOMAIN, "-o", plan.name,
                               "--timeout", str(timeout_s), *options],
                              capture_output=True, text=True, timeout=timeout_s + 30,
                              env={**os.environ, **(env or {})})
        return done.returncode, done.stdout + done.stderr


class Security(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.pki = os.path.join(cls.work.name, "pki")
        cls.other = os.path.join(cls.work.name, "other")
        for directory, identities in ((cls.pki, ["server:server", "alice:client", "bob:client", "eve:observer"]),
                                      (cls.other, ["mallory:client"])):
            subprocess.run([MAKE_SECURITY, directory, *identities], check=True, capture_output=True)
        cls.log = open(os.path.join(cls.work.name, "server.log"), "w+")
        cls.server = subprocess.Popen([SERVER, "--domain", DOMAIN, "--server-id", "secure", "--workers", "1",
                                       "--security", cls.pki, "--identity", "server"], stderr=cls.log)
        # The first secured call also waits out the handshake: no fixed sleep needed.
        code, out = call("--security", cls.pki, "--identity", "alice", timeout_s=30)
        if code != 0:
            cls.tearDownClass()
            raise AssertionError(f"the first secured call: exit code {code}\n{out}")

    @classmethod
    def tearDownClass(cls):
        cls.server.terminate()
        cls.server.wait(timeout=10)
        cls.log.close()
        cls.work.cleanup()

    def server_log(self):
        self.log.flush()
        with open(self.log.name) as log:
            return log.read()

    def secured(self, identity):
        return ["--security", self.pki, "--identity", identity]

    def test_clients_with_valid_identities_plan(self):
        code, out = call(*self.secured("alice"))
        self.assertEqual(code, 0, out)
        self.assertIn("planned by server secure", out)
        code, out = call("--client-id", "bob", env={"CYCLONEDDS_URI": "file://" + os.path.join(self.pki, "bob.xml")})
        self.assertEqual(code, 0, out)
        self.assertIn("from bob:", self.server_log())

    def test_a_client_without_security_sees_no_server(self):
        code, out = call(timeout_s=3)
        self.assertEqual(code, 3, out)
        self.assertIn("no snapplan-server is live", out)

    def test_an_identity_of_another_authority_sees_no_server(self):
        code, out = call("--security", self.other, "--identity", "mallory", timeout_s=3)
        self.assertEqual(code, 3, out)
        self.assertIn("no snapplan-server is live", out)
        self.assertNotIn("from mallory", self.server_log())

    def test_permissions_without_the_request_topic_are_refused(self):
        code, out = call(*self.secured("eve"), timeout_s=3)
        self.assertEqual(code, 3, out)
        self.assertIn("snapplan_PlanRequest", out)
        self.assertIn("Not Allowed By Security", out)

    def test_a_client_cannot_speak_for_another(self):
        code, out = call(*self.secured("alice"), "--client-id", "bob/as-alice", timeout_s=3)
        self.assertEqual(code, 3, out)
        self.assertIn("in partition snapplan/client/bob/as-alice (the DDS Security permissions do not allow it)",
                      out)
        self.assertNotIn("bob/as-alice", self.server_log())

    def watch(self, partition, *security):
        """A reply_watcher reading `partition` for 8 s, started and ready (or refused)."""
        watcher = subprocess.Popen([WATCHER, DOMAIN, partition, "8", *security], stdout=subprocess.PIPE, text=True)
        first = watcher.stdout.readline().strip()
        return watcher, first

    @staticmethod
    def replies(watcher):
        out, _ = watcher.communicate(timeout=30)
        last = out.strip().splitlines()[-1]
        assert last.startswith("replies "), out
        return int(last.split()[1])

    def test_replies_reach_only_the_client_that_asked(self):
        refused, first = self.watch("snapplan/client/alice/*", self.pki, "bob")
        refused.communicate(timeout=30)
        self.assertEqual(refused.returncode, 4, first)
        self.assertIn("not allow", first)
        watchers = {"bob's own": self.watch("snapplan/client/bob/*", self.pki, "bob"),
                    "unsecured": self.watch("snapplan/client/*"),
                    "alice's own": self.watch("snapplan/client/alice/*", self.pki, "alice")}
        for name, (watcher, first) in watchers.items():
            self.assertEqual(first, "ready", name)
        time.sleep(2)  # the secured watchers' handshakes
        for _ in range(CALLS):
            code, out = call(*self.secured("alice"))
            self.assertEqual(code, 0, out)
        counts = {name: self.replies(watcher) for name, (watcher, _) in watchers.items()}
        self.assertEqual(counts["bob's own"], 0)
        self.assertEqual(counts["unsecured"], 0)
        self.assertGreaterEqual(counts["alice's own"], CALLS)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
