#!/usr/bin/env python3
"""faults:history-bitflips — a changed bit anywhere in the history is found: `calidem status` reports
it as damaged, and the next `calidem calibrate` moves the history aside (history.h5.damaged-1),
keeps the records before the damage, computes the rest and gives the uninterrupted report.

Part 1, status: the fixture's history of the shipped stand-in study (343 evaluations, ~380 KB,
several HDF5 chunks per dataset) with one bit flipped, at ~270 offsets: the first 512 bytes (HDF5
superblock and root group), the last 90 (the whole-file SHA-256 line), the root attributes (format,
format_version, study_sha256), the stored study text, and evenly over the rest. Each time
`calidem status --json 1` must exit non-zero naming the history as damaged, or exit 0 with the
undamaged file's JSON (a bit that changes nothing; none is expected, since the last line is the
SHA-256 of all the rest).

Part 2, calibrate: the same on the fixture's small stand-in study (41 evaluations: a calibration
that computes them all again costs ~1 s), at ~30 of those kinds of offsets, each on a fresh copy
of its runs folder. Where status said damaged, `calidem calibrate` must exit 0 with the reference's
report, move the history aside as history.h5.damaged-1 and say so on stderr; the new history must
hold the study text as it was before the damage, and read by `calidem status`, equal the
reference's. Where status gave another error (an input error that names the file), calibrate may
refuse the same way (exit non-zero naming the file). Never may it exit 0 with another report.

Usage: history_bitflips.py CALIDEM WORK REFERENCE_STANDIN
"""
import json
import os
import shutil

import faultlib as F


def offsets(data, count, extra):
    """Offsets to flip: the first 512 bytes (every 8th), the last 90 (every 3rd), the bytes of
    named parts of the file, and `count` spread evenly over the rest."""
    n = len(data)
    out = set(range(0, 512, 8)) | set(range(n - 90, n, 3))
    for start, length, step in extra:
        out |= set(range(start, min(n, start + length), step))
    lo, hi = 512, n - 90
    out |= {lo + (hi - lo) * i // count for i in range(count)}
    return sorted(out)


def named_parts(data, study_text):
    """(start, length, step) of the root attributes' values and names and the stored study text."""
    parts = []
    for name, length, step in ((b"calidem-calibration-history", 27, 9), (b"format_version", 30, 10),
                               (b"study_sha256", 80, 20), (b"committed", 20, 7)):
        at = data.find(name)
        if at >= 0:
            parts.append((at, length, step))
    at = data.find(study_text)
    parts.append((at, len(study_text), max(1, len(study_text) // 12)))
    return parts


def flipped(data, offset):
    b = bytearray(data)
    b[offset] ^= 1 << (offset % 8)
    return bytes(b)


def stored_study(history):
    """The study text stored in an undamaged history: the JSON object (written with an indent of 2)
    that starts with its "comment"."""
    at = history.find(b'{\n  "comment"')
    end = history.find(b"\n}", at) + 2
    if at < 0 or end < 2:
        F.fail("the stored study text was not found in the history (a changed history layout?)")
    return history[at:end]


def body(calidem, work, refs):
    ref = refs[0]
    # ---- part 1: status on the shipped study's history ----
    study = "studies/quickstart_standin.json"
    good = open(f"{ref}/standin/runs/history.h5", "rb").read()
    text = stored_study(good)
    undamaged = F.load_json(f"{ref}/standin/status.json", "the reference status")
    case = f"{work}/status/runs"
    os.makedirs(case)
    offs = offsets(good, 160, named_parts(good, text))
    wrong, benign, kinds = [], 0, {}
    for off in offs:
        with open(f"{case}/history.h5", "wb") as f:
            f.write(flipped(good, off))
        r, st = F.status(calidem, study, case)
        if r.rc == 0:
            diff = F.differences(undamaged, st, ignored=F.STATUS_IGNORED)
            if diff:
                wrong.append(f"offset {off}: status exits 0 with another status: {diff[:3]}")
            benign += 1
        elif "damaged calibration history" in r.err and f"{case}/history.h5" in r.err:
            why = r.err.split("damaged calibration history", 1)[1].strip(": \n")[:60]
            kinds[why] = kinds.get(why, 0) + 1
        else:
            crash = f" (killed by signal {r.rc - 128})" if r.rc > 128 else ""
            wrong.append(f"offset {off}: status exits {r.rc}{crash} without naming the history as damaged: "
                         f"{r.err.strip()}")
    F.note(f"status on {len(offs)} flipped bits: {len(offs) - benign - len(wrong)} reported as damaged, "
           f"{benign} changed nothing, {len(wrong)} otherwise")
    for why, n in sorted(kinds.items(), key=lambda kv: -kv[1])[:8]:
        print(f"   {n:4d} x damaged: {why}")
    # ---- part 2: calibrate on the small study's history ----
    study = f"{ref}/small.json"
    report = f"{ref}/small/rep/report.json"
    small_status = F.load_json(f"{ref}/small/status.json", "the small reference status")
    good = open(f"{ref}/small/runs/history.h5", "rb").read()
    text = stored_study(good)
    parts = named_parts(good, text)
    picks = sorted(set(range(0, 512, 97)) | {len(good) - 1, len(good) - 40, len(good) - 70, len(good) - 89} |
                   {p[0] + p[1] // 2 for p in parts} | {p[0] for p in parts} |
                   {512 + (len(good) - 602) * i // 14 for i in range(14)})
    for i, off in enumerate(picks, 1):
        c = f"{work}/calibrate_{i}"
        shutil.copytree(f"{ref}/small/runs", f"{c}/runs")
        with open(f"{c}/runs/history.h5", "wb") as f:
            f.write(flipped(good, off))
        what = f"calibrate after a flipped bit at offset {off} of {len(good)}"
        st_run, _ = F.status(calidem, study, f"{c}/runs")
        damaged = st_run.rc != 0 and "damaged calibration history" in st_run.err
        r = F.run(F.calibrate(calidem, study, c), c)
        moved = os.path.exists(f"{c}/runs/history.h5.damaged-1")
        if r.rc == 0:
            try:
                F.same_report(report, f"{c}/rep/report.json", what)
            except F.Failed as e:
                wrong.append(f"{e} (exit 0 with another report)")
                continue
            problems = []
            if not moved:
                problems.append("history.h5.damaged-1 missing")
            if "moved it to" not in r.err:
                problems.append(f"stderr does not say the history was moved aside: {r.err.strip()!r}")
            if text not in open(f"{c}/runs/history.h5", "rb").read():
                problems.append("the new history does not hold the study text as it was before the damage")
            st2_run, st2 = F.status(calidem, study, f"{c}/runs")
            if st2 is None or F.differences(small_status, st2, ignored=F.STATUS_IGNORED):
                problems.append(f"status of the new history differs from the reference's: {st2_run.text()[:300]}")
            if problems:
                wrong.append(f"{what}: exit 0 with the reference report, but " + "; ".join(problems))
            else:
                shutil.rmtree(c)
        elif damaged:
            wrong.append(f"{what}: status says the history is damaged, but calibrate exits {r.rc} instead of moving "
                         f"it aside and computing the rest{' (it was moved)' if moved else ''}: {r.err.strip()}")
        elif f"{c}/runs/history.h5" not in r.err:
            crash = f" (killed by signal {r.rc - 128})" if r.rc > 128 else ""
            wrong.append(f"{what}: calibrate exits {r.rc}{crash} without naming the history: {r.err.strip()}")
        else:
            print(f"   offset {off}: not reported as damage, calibrate refuses (exit {r.rc}): {r.err.strip()[:160]}")
    F.note(f"calibrate on {len(picks)} flipped bits of the small study's history")
    if wrong:
        F.fail(f"{len(wrong)} flipped bits broke the guarantee (reproduce: flip the bit (offset % 8) of byte "
               f"OFFSET in a copy of a finished calibration's history.h5, then calidem status / calidem calibrate on "
               f"it):\n" + "\n".join(wrong))


F.main(body)
