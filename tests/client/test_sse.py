"""The Server-Sent Events parser (no server needed)."""

import io
import unittest

from gmdem_client.sse import Event, parse_lines, parse_stream, parse_text


class SseParserTest(unittest.TestCase):
    def test_gmdem_stream(self):
        text = (
            'id: 1\nevent: status\ndata: {"status":"queued","time":"t0"}\n\n'
            ": keep-alive\n\n"
            'id: 2\nevent: progress\ndata: {"fraction":0.5,"step":100,"message":"loading"}\n\n'
            'id: 3\nevent: status\ndata: {"status":"succeeded"}\n\n'
        )
        evs = list(parse_stream(io.BytesIO(text.encode())))
        self.assertEqual([e.event for e in evs], ["status", "progress", "status"])
        self.assertEqual([e.id for e in evs], ["1", "2", "3"])
        self.assertEqual(evs[1].json()["fraction"], 0.5)
        self.assertEqual(evs[2].json()["status"], "succeeded")
        self.assertEqual(parse_text(text), evs)

    def test_multiline_data_default_type_and_space(self):
        evs = parse_text("data:a\ndata:  b\n\n")
        self.assertEqual(evs, [Event(event="message", data="a\n b")])

    def test_crlf_and_cr_line_ends(self):
        evs = list(parse_stream(io.BytesIO(b"event: x\r\ndata: 1\r\n\r\nevent: y\rdata: 2\r\r")))
        self.assertEqual([(e.event, e.data) for e in evs], [("x", "1"), ("y", "2")])

    def test_bom_comment_and_unknown_fields(self):
        evs = list(parse_stream(io.BytesIO("\ufeffdata: 1\nfoo: bar\n:comment\n\n".encode())))
        self.assertEqual([e.data for e in evs], ["1"])

    def test_id_persists_and_nul_id_ignored_and_retry(self):
        evs = parse_text("id: 7\ndata: a\n\ndata: b\n\nid: x\0y\nretry: 1500\ndata: c\n\nretry: soon\ndata: d\n\n")
        self.assertEqual([e.id for e in evs], ["7", "7", "7", "7"])
        self.assertEqual([e.retry for e in evs], [None, None, 1500, 1500])

    def test_event_without_data_and_truncated_tail_are_dropped(self):
        self.assertEqual(parse_text("event: status\n\n"), [])
        self.assertEqual(list(parse_stream(io.BytesIO(b"data: complete\n\ndata: cut off"))),
                         [Event(data="complete")])

    def test_field_without_colon(self):
        evs = parse_text("data\n\n")
        self.assertEqual(evs, [Event(data="")])

    def test_parse_lines_accepts_chunks(self):
        evs = list(parse_lines(["event: a\n", "data: 1\n", "\n", "data: 2\n\n"]))
        self.assertEqual([(e.event, e.data) for e in evs], [("a", "1"), ("message", "2")])

    def test_json_helpers(self):
        self.assertIsNone(Event(data="not json").json_or_none())
        with self.assertRaises(ValueError):
            Event(data="{").json()


if __name__ == "__main__":
    unittest.main()
