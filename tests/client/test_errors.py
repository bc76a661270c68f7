"""Problem-details parsing into typed exceptions (no server needed)."""

import json
import unittest

from gmdem_client.errors import (
    Conflict,
    FieldError,
    JobFailed,
    NotFound,
    ProblemError,
    ServerUnreachable,
    Unauthorized,
    ValidationError,
    problem_from_response,
)


class ProblemParsingTest(unittest.TestCase):
    def test_validation_problem(self):
        body = {
            "type": "urn:gmdem:problem:validation", "title": "The request body is not a valid document",
            "status": 422, "detail": "the job is not valid; see errors",
            "errors": [{"pointer": "/loading/numerical_speed_mm_s", "message": "must be > 0"},
                       {"pointer": "/specimen/colour", "message": "unknown key"}],
        }
        e = problem_from_response(422, json.dumps(body).encode(), "application/problem+json", "Unprocessable")
        self.assertIsInstance(e, ValidationError)
        self.assertIsInstance(e, ProblemError)
        self.assertEqual(e.status, 422)
        self.assertEqual(e.type, "urn:gmdem:problem:validation")
        self.assertEqual(e.title, body["title"])
        self.assertEqual(e.detail, body["detail"])
        self.assertEqual(e.errors[0], FieldError("/loading/numerical_speed_mm_s", "must be > 0"))
        self.assertEqual(str(e.errors[1]), "/specimen/colour: unknown key")
        self.assertIn("/specimen/colour: unknown key", str(e))
        self.assertEqual(e.to_dict()["errors"][1]["pointer"], "/specimen/colour")

    def test_classes_by_status(self):
        for status, cls in [(400, ValidationError), (401, Unauthorized), (404, NotFound), (409, Conflict),
                            (422, ValidationError), (500, ProblemError), (413, ProblemError)]:
            e = problem_from_response(status, b'{"title": "t", "status": %d}' % status)
            self.assertIs(type(e), cls, status)
            self.assertEqual(e.status, status)

    def test_non_json_body(self):
        e = problem_from_response(502, b"<html>bad gateway</html>", "text/html", "Bad Gateway")
        self.assertIs(type(e), ProblemError)
        self.assertEqual(e.title, "Bad Gateway")
        self.assertIn("bad gateway", e.detail)
        self.assertEqual(e.errors, [])
        long = problem_from_response(500, b"x" * 5000)
        self.assertLess(len(long.detail), 600)

    def test_empty_body_and_missing_fields(self):
        e = problem_from_response(404, b"", "", "Not Found")
        self.assertIsInstance(e, NotFound)
        self.assertEqual(e.title, "Not Found")
        self.assertEqual(e.type, "about:blank")
        e = problem_from_response(422, b'{"errors": ["plain string", {"pointer": "/a"}]}')
        self.assertEqual(e.errors, [FieldError("", "plain string"), FieldError("/a", "")])

    def test_unreachable_and_job_failed_messages(self):
        e = ServerUnreachable("http://127.0.0.1:1", "connection refused", 4)
        self.assertIn("after 4 attempts", str(e))
        jf = JobFailed({"id": "j1", "status": "failed", "problem": {"detail": "bad numerics"}})
        self.assertIn("bad numerics", str(jf))
        self.assertEqual(jf.status, "failed")


if __name__ == "__main__":
    unittest.main()
