#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Checks a followd-v4l2-probe JSON report (tools/v4l2-probe) from vivid.

  capture REPORT --frames N --width W --height H
      N frames of W x H arrived, kernel timestamps strictly increasing and on
      CLOCK_MONOTONIC (the probe's own clock)
  newest REPORT --pause-s P --buffers B
      the probe was SIGSTOPped for P s while vivid filled all B buffers: on
      resume the backend must hand out only the newest queued frame and count
      the older ones as dropped, where a FIFO would deliver all B in a row
  unplug REPORT --frames N
      the device vanished mid-stream (unbind + rmmod) and came back (modprobe):
      the backend reported the loss, reconnected and still delivered N frames
One PASS/FAIL line per property; exit 1 on any FAIL. The probe's own `ok`
is printed, not required: it also demands that no stamp lead the clock,
which vivid's computed stamps may do by a fraction of a period (see below).
"""
import argparse
import json
import sys

failed = 0


def check(ok, what):
    global failed
    print(('PASS: ' if ok else 'FAIL: ') + what)
    failed += 0 if ok else 1
    return ok


def summary(r):
    s = r.get('stats', {})
    ages = r.get('age_ns', [])
    print(f"probe: ok={r.get('ok')} captured={r.get('captured')} negotiated={r.get('negotiated')} "
          f"measured_fps={r.get('measured_fps', 0):.2f} stats={s} last_error={r.get('last_error')!r}")
    if ages:
        srt = sorted(ages)
        print(f"capture-to-userspace age: median {srt[len(srt) // 2] / 1e6:.2f} ms, "
              f"max {srt[-1] / 1e6:.2f} ms over {len(ages)} frames")


def stamps_ok(a, r):
    t = r.get('timestamps_ns', [])
    check(len(t) >= 2 and all(b > a for a, b in zip(t, t[1:])),
          f'kernel timestamps strictly increasing ({len(t)} stamps)')
    check(r.get('stats', {}).get('non_monotonic_stamps', 1) == 0,
          'every buffer carried V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC')
    # vivid does not stamp at DQBUF time: it computes each stamp from its
    # frame schedule (stream start + sequence * period, end of frame at 90 %
    # of the period), so a stamp can lead the reader's clock by up to one
    # period. A stamp on another clock (REALTIME, BOOTTIME after a suspend)
    # would be off by far more.
    period_ns = 1e9 / a.fps
    ages = r.get('age_ns', [])
    lead = -min(ages) if ages else 0
    check(bool(ages) and lead <= period_ns,
          f'stamps on the probe\'s CLOCK_MONOTONIC (largest lead {max(lead, 0) / 1e6:.1f} ms '
          f'<= one frame period {period_ns / 1e6:.0f} ms)')


def cmd_capture(a, r):
    summary(r)
    check(r.get('captured') == a.frames, f"captured {r.get('captured')} frames, want {a.frames}")
    n = r.get('negotiated', {})
    check(n.get('width') == a.width and n.get('height') == a.height,
          f"negotiated {n.get('width')}x{n.get('height')}, want {a.width}x{a.height}")
    check(r.get('sizes_match') is True, 'every frame image has the negotiated size (BGR8)')
    stamps_ok(a, r)
    check(r.get('stats', {}).get('losses', 1) == 0, 'no device loss in a plain capture')


def cmd_newest(a, r):
    summary(r)
    stamps_ok(a, r)
    t, ages, seq = r.get('timestamps_ns', []), r.get('age_ns', []), r.get('sequence', [])
    # When each frame was handed out: its stamp plus its age. The stall is the
    # longest gap between two hand-outs.
    d = [x + g for x, g in zip(t, ages)]
    if not check(len(d) >= 3, 'enough frames to find the stall'):
        return
    k = max(range(len(d) - 1), key=lambda i: d[i + 1] - d[i])
    gap_s = (d[k + 1] - d[k]) / 1e9
    check(gap_s >= a.pause_s * 0.75, f'the consumer stalled mid-stream ({gap_s:.2f} s between frames {k} and {k + 1})')
    # vivid fills the B queued buffers within B frame periods of the stall's
    # start, i.e. well inside its first half. A FIFO hands out all of them
    # after the stall, in sequence. Newest-frame hands out the newest only,
    # after at most one frame the probe had already dequeued when it was
    # stopped (the in-flight frame, sequence + 1).
    during = [i for i in range(k + 1, len(t)) if t[i] < d[k] + (d[k + 1] - d[k]) / 2]
    print(f'frames captured during the stall and handed out after it: {len(during)} (sequence '
          f'{[seq[i] for i in during]}; before the stall: {seq[max(0, k - 2):k + 1]})')
    check(1 <= len(during) <= 2, f'after the stall at most the in-flight frame and the newest queued '
          f'one handed out ({len(during)}; a FIFO would hand out about {a.buffers})')
    # Within the first two hand-outs after the stall the sequence must skip
    # the older queued frames: either the first is already the newest queued
    # one, or the first is the in-flight frame and the second skips. The
    # second may even be a frame from after the stall: re-queuing the
    # in-flight frame's buffer lets vivid fill it while the probe converts,
    # and then that one is the newest (seen on a loaded CI host: 18 -> 19 in
    # flight, then a post-stall frame). A FIFO steps +1, +1.
    after = seq[k:k + 3]
    jumps = [b - a_ for a_, b in zip(after, after[1:])]
    if check(len(jumps) == 2, f'two frames handed out after the stall (sequence {after})'):
        check(max(jumps) >= a.buffers - 2, f'the newest skips the older queued frames (sequence '
              f'{" -> ".join(str(x) for x in after)}, largest step +{max(jumps)} >= {a.buffers - 2})')
    check(r.get('stats', {}).get('dropped', 0) >= a.buffers - 1,
          f"dropped counter {r.get('stats', {}).get('dropped')} >= {a.buffers - 1}")
    check(r.get('captured') == a.frames, f"captured {r.get('captured')} frames, want {a.frames}")


def cmd_unplug(a, r):
    summary(r)
    s = r.get('stats', {})
    check(s.get('losses', 0) >= 1, f"device loss reported (losses={s.get('losses')})")
    check(s.get('reconnects', 0) >= 1, f"reconnected after the loss (reconnects={s.get('reconnects')})")
    check(r.get('captured') == a.frames, f"captured {r.get('captured')} frames across the unplug, want {a.frames}")
    stamps_ok(a, r)
    check(r.get('sizes_match') is True, 'frames after the reconnect have the negotiated size')


def main():
    p = argparse.ArgumentParser()
    p.add_argument('command', choices=['capture', 'newest', 'unplug'])
    p.add_argument('report')
    p.add_argument('--frames', type=int, required=True)
    p.add_argument('--width', type=int, default=640)
    p.add_argument('--height', type=int, default=480)
    p.add_argument('--pause-s', type=float, default=2.0)
    p.add_argument('--buffers', type=int, default=4)
    p.add_argument('--fps', type=float, default=25.0)
    a = p.parse_args()
    try:
        r = json.load(open(a.report))
    except (OSError, ValueError) as e:
        check(False, f'probe report {a.report} readable: {e}')
        return 1
    {'capture': cmd_capture, 'newest': cmd_newest, 'unplug': cmd_unplug}[a.command](a, r)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
