#!/usr/bin/env python3
"""Mutation campaign against the release binary: mutated URDF files through
`safetrack dynamics --urdf FILE`, and mutated JSON lines through `safetrack dynamics`.

Each input ends in one of:
  clean error  exit status 1 or 2 and one short line ("error: ..." on stderr for a model,
               {"error": "line N: ..."} on stdout for a JSON line), no panic
  accepted     exit status 0; a loaded model is then fed one JSON line of zeros, whose
               answer must be JSON without null
  crash        a panic, a signal, or an answer that is not what the interface promises
  hang         still running after --timeout seconds

Usage: python3 fuzz/mutate.py [--bin target/release/safetrack] [--urdf 500] [--json 300]
Exits 1 if any input crashed or hung. Deterministic for a given --seed.
"""

import argparse
import json
import pathlib
import random
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF_SEEDS = sorted(
    [ROOT / "models" / "sawyer.urdf"]
    + list((ROOT / "crates" / "dynamics" / "tests" / "models").glob("*.urdf"))
    + list((ROOT / "fuzz" / "seeds" / "urdf").glob("*.urdf"))
)
JSON_SEEDS = [
    '{"q": [0, -1.18, 0, 0, 2.18, 0, -1.0008, 3.3161]}',
    '{"q": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8], "v": [1, 1, 1, 1, 1, 1, 1, 1], '
    '"a": [0.5, 0, 0, 0, 0, 0, 0, -0.5], "tau": [0, 0, 0, 0, 0, 0, 0, 1]}',
]
BAD_NUMBERS = ["nan", "NaN", "inf", "-inf", "Infinity", "1e309", "-1", "0", "", "abc",
               "1 2", "0x10", "1e-320", "-0", "${x}", "1,5", "9" * 400, "x" * 100_000]
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar",
               "ball", "", "REVOLUTE"]


URDF_MUTATIONS = ['bad number', 'token inserted', 'line deleted', 'line duplicated', 'cut', 'joint type', 'lower/upper swapped', 'name changed', 'robot twice', 'deep nesting', 'many elements', 'closing tags dropped', 'tag renamed', 'long value', 'bytes flipped', 'junk spliced']
JSON_MUTATIONS = ['number replaced', 'entry dropped', 'cut', 'key renamed', 'deep array', 'overflow', 'nested junk key', 'length changed', 'bytes flipped', 'byte spliced']


def mutate_urdf(text: str, rng: random.Random) -> tuple[bytes, str]:
    """A mutant and the name of the mutation."""
    attrs = list(re.finditer(r'(\w+)="([^"]*)"', text))
    choice = rng.randrange(16)
    if choice == 0 and attrs:  # a value replaced by a bad number
        m = rng.choice(attrs)
        text = text[: m.start(2)] + rng.choice(BAD_NUMBERS) + text[m.end(2):]
    elif choice == 1 and attrs:  # a value with a token inserted into it
        m = rng.choice(attrs)
        v = m.group(2).split() or [""]
        v.insert(rng.randrange(len(v) + 1), rng.choice(BAD_NUMBERS[:12]))
        text = text[: m.start(2)] + " ".join(v) + text[m.end(2):]
    elif choice == 2:  # a line deleted
        lines = text.splitlines(True)
        del lines[rng.randrange(len(lines))]
        text = "".join(lines)
    elif choice == 3:  # a line duplicated
        lines = text.splitlines(True)
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
        text = "".join(lines)
    elif choice == 4:  # cut anywhere
        text = text[: rng.randrange(len(text))]
    elif choice == 5:  # a joint type changed
        text = re.sub(r'type="\w*"', f'type="{rng.choice(JOINT_TYPES)}"', text,
                      count=rng.randint(1, 3))
    elif choice == 6:  # lower and upper swapped
        text = re.sub(r'lower="([^"]*)" upper="([^"]*)"', r'lower="\2" upper="\1"', text)
    elif choice == 7:  # a name emptied or changed (breaks references)
        names = list(re.finditer(r'(name|link)="([^"]*)"', text))
        if names:
            m = rng.choice(names)
            text = text[: m.start(2)] + rng.choice(["", " ", m.group(2) + "x", "a"]) + text[m.end(2):]
    elif choice == 8:  # the whole robot twice
        text = text + "\n" + text
    elif choice == 9:  # deep nesting somewhere
        n = rng.choice([100, 255, 256, 300, 5000, 20000])
        i = text.find("<link")
        text = text[:i] + "<x>" * n + "</x>" * n + text[i:]
    elif choice == 10:  # many elements
        n = rng.choice([1000, 50_000, 200_000])
        i = text.find("</robot>")
        text = text[:i] + "<visual/>" * n + text[i:]
    elif choice == 11:  # closing tags dropped
        text = re.sub(r"</\w+>", "", text, count=rng.randint(1, 5))
    elif choice == 12:  # a tag name changed
        tags = list(re.finditer(r"<(\w+)", text))
        m = rng.choice(tags)
        text = text[: m.start(1)] + rng.choice(["robot", "link", "joint", "origin", "zz"]) + text[m.end(1):]
    elif choice == 13:  # a very long attribute value
        m = rng.choice(attrs) if attrs else None
        if m:
            text = text[: m.start(2)] + "y" * rng.choice([1000, 100_000]) + text[m.end(2):]
    data = text.encode()
    if choice == 14:  # bytes flipped, possibly invalid UTF-8
        b = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        data = bytes(b)
    elif choice == 15:  # junk spliced in
        i = rng.randrange(len(data))
        data = data[:i] + rng.choice([b"\xff\xfe", b"<", b">", b"&", b"<!--", b"]]>", b"\0", b"<?x ?>", b"&#0;"]) + data[i:]
    return data, URDF_MUTATIONS[choice]


def mutate_json(line: str, rng: random.Random) -> tuple[bytes, str]:
    choice = rng.randrange(10)
    if choice == 0:
        nums = list(re.finditer(r"-?\d+(\.\d+)?", line))
        m = rng.choice(nums)
        line = line[: m.start()] + rng.choice(["1e308", "-1e308", "1e309", "NaN", "null", '"1"',
                                                 "[]", "{}", "true", "1e-400", "9" * 500]) + line[m.end():]
    elif choice == 1:
        line = line.replace(", ", ", " * rng.randint(0, 2), 1)
        line = re.sub(r"\[([^\]]*)\]", lambda m: "[" + m.group(1).rsplit(",", 1)[0] + "]", line, count=1)
    elif choice == 2:
        line = line[: rng.randrange(len(line))]
    elif choice == 3:
        line = line.replace('"q"', rng.choice(['"Q"', '"q "', '"v"', '"tau"', '""']), 1)
    elif choice == 4:
        line = "[" * rng.choice([10, 127, 128, 5000]) + line
    elif choice == 5:
        line = '{"q": [' + ", ".join(["1e308"] * 8) + '], "v": [' + ", ".join(["1e308"] * 8) + "]}"
    elif choice == 6:
        line = line.replace("{", '{"a": ' + "[" * 200 + "]" * 200 + ", ", 1)
    elif choice == 7:
        line = '{"q": [' + ", ".join(["0"] * rng.choice([0, 7, 9, 100_000])) + "]}"
    data = line.encode()
    if choice == 8:
        b = bytearray(data)
        for _ in range(rng.randint(1, 4)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        data = bytes(b)
    elif choice == 9:
        i = rng.randrange(len(data))
        data = data[:i] + rng.choice([b"\xff", b"\xc3", b"\r", b"\0", b"\t"]) + data[i:]
    return data, JSON_MUTATIONS[choice]


def blank(segment: bytes) -> bool:
    """Whether `safetrack dynamics` skips this line (UTF-8 and only whitespace)."""
    try:
        return segment.decode().strip() == ""
    except UnicodeDecodeError:
        return False


def classify(proc_or_none, what):
    """(outcome, detail) for a finished run; proc None means it timed out."""
    if proc_or_none is None:
        return "hang", what
    p = proc_or_none
    err = p.stderr.decode(errors="replace")
    if p.returncode < 0 or "panicked" in err or p.returncode not in (0, 1, 2):
        return "crash", f"{what}: exit {p.returncode}: {err[-300:]}"
    return None, None


def run(cmd, stdin, timeout):
    try:
        return subprocess.run(cmd, input=stdin, capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None


def check_answers(out: bytes, expected: int, what: str):
    """Every line answered with JSON (no null); (crash detail or None, errors seen)."""
    lines = out.decode().splitlines()
    if len(lines) != expected:
        return f"{what}: {len(lines)} answers for {expected} lines", 0
    errors = 0
    for line in lines:
        v = json.loads(line)
        if "error" in v:
            e = v["error"]
            if "\n" in e or len(e) > 1000 or not e.startswith("line "):
                return f"{what}: unclear error {e[:200]!r}", 0
            errors += 1
        elif "null" in line:
            return f"{what}: null in an answer", 0
    return None, errors


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "safetrack"))
    ap.add_argument("--urdf", type=int, default=500)
    ap.add_argument("--json", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--messages", help="write every error line here, for review")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    counts = {"clean error": 0, "accepted": 0, "crash": 0, "hang": 0}
    problems = []
    messages = []
    accepted = {}  # mutation -> how many of its mutants were accepted
    seeds = [p.read_text() for p in URDF_SEEDS]
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "mutant.urdf"
        for k in range(args.urdf):
            data, label = mutate_urdf(rng.choice(seeds), rng)
            path.write_bytes(data)
            what = f"urdf #{k}"
            p = run([args.bin, "dynamics", "--urdf", str(path), "--info"], b"", args.timeout)
            outcome, detail = classify(p, what)
            if outcome is None and p.returncode != 0:
                errs = [l for l in p.stderr.decode(errors="replace").splitlines() if l.startswith("error")]
                if len(errs) == 1 and len(errs[0]) < 1000 and not p.stdout:
                    outcome = "clean error"
                    messages.append(f"{what}: {errs[0]}")
                else:
                    outcome, detail = "crash", f"{what}: unclear refusal {p.stderr[:300]!r}"
            elif outcome is None:
                dof = json.loads(p.stdout)["dof"]
                line = json.dumps({"q": [0.0] * dof, "v": [0.1] * dof}).encode() + b"\n"
                q = run([args.bin, "dynamics", "--urdf", str(path)], line, args.timeout)
                outcome, detail = classify(q, what + " (evaluating)")
                if outcome is None:
                    bad, _ = check_answers(q.stdout, 1, what)
                    outcome, detail = ("crash", bad) if bad else ("accepted", None)
            counts[outcome] += 1
            if outcome == "accepted":
                accepted["urdf: " + label] = accepted.get("urdf: " + label, 0) + 1
            if detail:
                problems.append(detail)
                (pathlib.Path(tmp).parent / f"safetrack-mutant-{k}.urdf").write_bytes(data)
        for k in range(args.json):
            data, label = mutate_json(rng.choice(JSON_SEEDS), rng)
            what = f"json #{k}"
            # The mutant between two good lines: it is answered in place, the next one too.
            stdin = JSON_SEEDS[0].encode() + b"\n" + data + b"\n" + JSON_SEEDS[1].encode() + b"\n"
            p = run([args.bin, "dynamics"], stdin, args.timeout)
            outcome, detail = classify(p, what)
            if outcome is None:
                expected = 2 + sum(1 for seg in data.split(b"\n") if not blank(seg))
                bad, errors = check_answers(p.stdout, expected, what)
                if bad:
                    outcome, detail = "crash", bad
                elif (errors > 0) != (p.returncode == 1):
                    outcome, detail = "crash", f"{what}: exit {p.returncode} with {errors} errors"
                else:
                    outcome = "clean error" if errors else "accepted"
                    messages += [f"{what}: {l}" for l in p.stdout.decode().splitlines() if '"error"' in l]
            counts[outcome] += 1
            if outcome == "accepted":
                accepted["json: " + label] = accepted.get("json: " + label, 0) + 1
            if detail:
                problems.append(detail + f" input {data[:120]!r}")
    if args.messages:
        pathlib.Path(args.messages).write_text("\n".join(messages) + "\n")
    total = args.urdf + args.json
    print(f"inputs tried: {total} ({args.urdf} URDF files, {args.json} JSON lines)")
    for name, n in counts.items():
        print(f"  {name:<12} {n}")
    print("  accepted, by mutation: " + ", ".join(f"{k} {n}" for k, n in sorted(accepted.items())))
    for p in problems[:20]:
        print("  !", p)
    return 1 if counts["crash"] or counts["hang"] else 0


if __name__ == "__main__":
    sys.exit(main())
