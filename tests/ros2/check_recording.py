"""What Foxglove's readers saw of an MCAP recording of a serve_fastdds_test exchange
(tests/mcap/js/read_mcap.js's JSON), against the peer's answers. Prints one line per problem.

  check_recording.py READ_MCAP_JSON ANSWERS.jsonl... COUNT

COUNT answers, all recorded; the queries recorded are one fewer: the recorder reads with ROS 2's
default QoS (reliable), which does not match the one best-effort (sensor-data) publisher.
"""
import json
import sys

got = json.load(open(sys.argv[1]))
answers = {}
for path in sys.argv[2:-1]:
    for line in open(path):
        if line.strip():
            a = json.loads(line)
            answers[a["query_id"]] = a
want = int(sys.argv[-1])
problems = list(got.get("errors", []))
instructions = [m for m in got["messages"] if m["topic"] == "/aben/fetch_instruction"]
queries = [m for m in got["messages"] if m["topic"] == "/aben/fetch_query"]
if len(instructions) != want:
    problems.append(f"{len(instructions)} instructions in the recording, not {want}")
if len(queries) != want - 1:
    problems.append(f"{len(queries)} queries in the recording, not {want - 1}")
for m in instructions + queries:
    if "decoded" not in m:
        problems.append(f"{m['topic']} #{m['sequence']}: not decoded: {m.get('decodeError')}")
for m in instructions:
    d = m.get("decoded", {})
    a = answers.get(d.get("query_id"))
    if a is None:
        problems.append(f"instruction for {d.get('query_id')!r}: not among the peer's answers")
    elif d["instruction"] != a["instruction"] or d["header"]["frame_id"] != a["header"]["frame_id"]:
        problems.append(f"{d['query_id']}: recorded {d['instruction']!r}, answered {a['instruction']!r}")
stats = got.get("statistics") or {}
if str(stats.get("messageCount")) != str(2 * want - 1):
    problems.append(f"the statistics count {stats.get('messageCount')} messages, not {2 * want - 1}")
if not got.get("chunkIndexes"):
    problems.append("no chunk index")
print("\n".join(problems))
