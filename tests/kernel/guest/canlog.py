#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Checks a `candump -L` recording of a CANopen bus against what the CiA 402
master (followd) and its drives must put on it. Subcommands:

  frames LOG        NMT, SDO request/response pairs, RPDO/TPDO and heartbeats
                    per node, and no frame on a COB-ID outside the CANopen set
  moving LOG        exit 0 once a drive's TPDO1 reports non-zero velocity
  enabled LOG       exit 0 once every drive's TPDO1 reports Operation Enabled
  master-loss LOG   after the master's last frame, every drive leaves
                    Operation Enabled and reaches zero velocity within its
                    heartbeat consumer time-out (plus the stated allowance)
  final-stop LOG    the master's last RPDO to every drive commands zero
                    velocity with a controlword that is not Enable Operation,
                    and the drive's last TPDO1 says it is not enabled
  command-rate LOG  no second of the recording carries more velocity commands
                    (RPDO1 with Enable Operation) to a drive than one per
                    --period-ms (the servo period), +10 % and +5 for the hand-
                    overs between the bench's loops (each sends at once)

Frame layouts (hal/linux/canopen_drive.cpp): RPDO1 0x200+id = controlword u16,
target velocity i32; TPDO1 0x180+id = statusword u16, velocity actual i32;
TPDO2 0x280+id = position actual i32. All little-endian.
Prints what it found and one PASS/FAIL line per property; exit 1 on any FAIL.
"""
import argparse
import struct
import sys

NMT, EMCY, TPDO1, RPDO1, TPDO2, SDO_TX, SDO_RX, HEARTBEAT = (
    0x000, 0x080, 0x180, 0x200, 0x280, 0x580, 0x600, 0x700)


def load(path):
    """[(t_s, cob_id, bytes)] from lines "(1700000000.123456) vcan0 123#DEADBEEF"."""
    frames = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) != 3 or '#' not in parts[2]:
                continue
            ident, data = parts[2].split('#', 1)
            if data.startswith('R'):  # remote request: no payload
                data = ''
            frames.append((float(parts[0].strip('()')), int(ident, 16), bytes.fromhex(data)))
    return frames


def dropped_frames(path):
    """Frames candump -d says its socket dropped (its "DROPCOUNT: dropped N
    CAN frame(s) on 'vcan0' socket (total drops M)" lines): a recording with
    drops cannot show what the master's last frames were."""
    total = 0
    with open(path) as f:
        for line in f:
            if line.startswith('DROPCOUNT:'):
                total = max(total, int(line.rsplit('total drops', 1)[1].strip(' )\n')))
    return total


class Report:
    def __init__(self):
        self.failed = 0

    def check(self, ok, what):
        print(('PASS: ' if ok else 'FAIL: ') + what)
        self.failed += 0 if ok else 1
        return ok

    def done(self):
        return 1 if self.failed else 0


def operation_enabled(statusword):
    # CiA 402 statusword: xxxx xxxx x01x 0111 = Operation Enabled
    return (statusword & 0x006F) == 0x0027


def tpdo1(frames, node):
    out = []
    for t, i, d in frames:
        if i == TPDO1 + node and len(d) >= 6:
            sw, vel = struct.unpack_from('<Hi', d)
            out.append((t, sw, vel))
    return out


def cmd_frames(a, frames):
    r = Report()
    nodes, master = a.nodes, a.master
    allowed = {NMT, HEARTBEAT + master}
    for n in nodes:
        allowed |= {EMCY + n, TPDO1 + n, RPDO1 + n, TPDO2 + n, SDO_TX + n, SDO_RX + n, HEARTBEAT + n}
    counts = {}
    for _, i, _ in frames:
        counts[i] = counts.get(i, 0) + 1
    print('frames per COB-ID: ' + ', '.join(f'0x{i:03X}={c}' for i, c in sorted(counts.items())))
    r.check(len(frames) > 0, f'the recording has frames ({len(frames)})')
    stray = sorted(set(counts) - allowed)
    r.check(not stray, 'every frame is on a CANopen COB-ID of nodes %s / master %d%s' % (
        nodes, master, '' if not stray else ' (stray: ' + ', '.join(f'0x{i:03X}' for i in stray) + ')'))
    # NMT: 2 bytes (command, node id; 0 = all). 0x01 = start remote node.
    nmt = [d for _, i, d in frames if i == NMT]
    r.check(all(len(d) == 2 for d in nmt), f'NMT frames on 0x000 are 2 bytes ({len(nmt)} frames)')
    r.check(counts.get(HEARTBEAT + master, 0) >= 2,
            f'master heartbeat on 0x{HEARTBEAT + master:03X} ({counts.get(HEARTBEAT + master, 0)} frames)')
    for n in nodes:
        r.check(any(d[:1] == b'\x01' and d[1] in (0, n) for d in nmt if len(d) == 2),
                f'node {n}: NMT start (0x000 #01{n:02X} or #0100)')
        r.check(counts.get(HEARTBEAT + n, 0) >= 1,
                f'node {n}: heartbeat on 0x{HEARTBEAT + n:03X} ({counts.get(HEARTBEAT + n, 0)} frames)')
        # Every expedited SDO request (client -> 0x600+id) is answered on
        # 0x580+id for the same index/subindex, in order.
        reqs = [d for _, i, d in frames if i == SDO_RX + n]
        resps = [d for _, i, d in frames if i == SDO_TX + n]
        r.check(len(reqs) > 0, f'node {n}: SDO requests on 0x{SDO_RX + n:03X} ({len(reqs)})')
        unanswered = 0
        pending = list(resps)
        for q in reqs:
            key = q[1:4]
            k = next((j for j, p in enumerate(pending) if p[1:4] == key), None)
            if k is None:
                unanswered += 1
            else:
                pending = pending[k + 1:]
        r.check(len(reqs) > 0 and unanswered == 0,
                f'node {n}: every SDO request answered on 0x{SDO_TX + n:03X} for its index/sub '
                f'({len(resps)} responses, {unanswered} unanswered)')
        aborts = [p for p in resps if p[:1] == b'\x80']
        for p in aborts:
            print(f'  node {n}: SDO abort 0x{struct.unpack_from("<H", p, 1)[0]:04X}:{p[3]} '
                  f'code 0x{struct.unpack_from("<I", p, 4)[0]:08X}')
        r.check(counts.get(RPDO1 + n, 0) > 0,
                f'node {n}: RPDO1 (commands) on 0x{RPDO1 + n:03X} ({counts.get(RPDO1 + n, 0)})')
        fb = tpdo1(frames, n)
        r.check(len(fb) > 0, f'node {n}: TPDO1 (status, velocity) on 0x{TPDO1 + n:03X} ({len(fb)})')
        r.check(any(operation_enabled(sw) for _, sw, _ in fb), f'node {n}: reached Operation Enabled')
        r.check(any(v != 0 for _, _, v in fb), f'node {n}: moved (non-zero velocity actual)')
    return r.done()


def cmd_moving(a, frames):
    moving = [n for n in a.nodes if any(v != 0 and operation_enabled(sw) for _, sw, v in tpdo1(frames, n))]
    return 0 if moving else 1


def cmd_enabled(a, frames):
    return 0 if all(any(operation_enabled(sw) for _, sw, _ in tpdo1(frames, n)) for n in a.nodes) else 1


def master_frames(frames, a):
    ids = {NMT, HEARTBEAT + a.master} | {RPDO1 + n for n in a.nodes} | {SDO_RX + n for n in a.nodes}
    return [f for f in frames if f[1] in ids]


def recording_complete(r, a):
    return r.check(a.dropped == 0, f'the recording is complete (candump dropped {a.dropped} frames)')


def cmd_master_loss(a, frames):
    r = Report()
    recording_complete(r, a)
    mine = master_frames(frames, a)
    if not r.check(len(mine) > 0, 'the master sent frames before it was killed'):
        return r.done()
    t_last = mine[-1][0]
    limit_s = a.timeout_ms / 1000.0
    print(f'master last frame at {t_last:.6f} (0x{mine[-1][1]:03X}); '
          f'consumer time-out {a.timeout_ms} ms, allowance {a.allowance_ms} ms')
    for n in a.nodes:
        fb = tpdo1(frames, n)
        before = [x for x in fb if x[0] <= t_last]
        after = [x for x in fb if x[0] > t_last]
        r.check(bool(before) and operation_enabled(before[-1][1]) and before[-1][2] != 0,
                f'node {n}: was enabled and moving when the master died '
                f'(last TPDO1 before: {"sw=0x%04X v=%d" % before[-1][1:] if before else "none"})')
        left = next((t for t, sw, _ in after if not operation_enabled(sw)), None)
        stopped = next((t for t, sw, v in after if v == 0 and not operation_enabled(sw)), None)
        if left is None or stopped is None:
            r.check(False, f'node {n}: never left Operation Enabled / never stopped after the master died')
            continue
        react_ms = (left - t_last) * 1000
        stop_ms = (stopped - t_last) * 1000
        print(f'node {n}: left Operation Enabled {react_ms:.0f} ms, zero velocity {stop_ms:.0f} ms '
              f'after the master\'s last frame')
        # Leaving Operation Enabled before the consumer time-out would mean
        # something other than the heartbeat loss stopped it.
        r.check(react_ms >= a.timeout_ms * 0.5,
                f'node {n}: kept running until its heartbeat time-out ({react_ms:.0f} ms >= {a.timeout_ms / 2:.0f} ms)')
        r.check(react_ms <= a.timeout_ms + a.allowance_ms,
                f'node {n}: reacted within time-out + allowance ({react_ms:.0f} <= {a.timeout_ms + a.allowance_ms} ms)')
        r.check(stop_ms <= a.timeout_ms + a.allowance_ms + a.ramp_ms,
                f'node {n}: at zero velocity within time-out + allowance + ramp '
                f'({stop_ms:.0f} <= {a.timeout_ms + a.allowance_ms + a.ramp_ms} ms)')
        r.check(all(v == 0 for t, _, v in after if t >= stopped),
                f'node {n}: stayed at zero velocity afterwards')
    return r.done()


def cmd_final_stop(a, frames):
    r = Report()
    recording_complete(r, a)
    for n in a.nodes:
        cmds = [(t, struct.unpack_from('<Hi', d)) for t, i, d in frames if i == RPDO1 + n and len(d) >= 6]
        if not r.check(bool(cmds), f'node {n}: master sent RPDO1 commands ({len(cmds)})'):
            continue
        if a.require_motion:
            r.check(any(v != 0 for _, (_, v) in cmds), f'node {n}: commanded non-zero velocity while running')
        t, (cw, v) = cmds[-1]
        print(f'node {n}: last RPDO1 at {t:.6f}: controlword 0x{cw:04X}, target velocity {v}')
        r.check(v == 0, f'node {n}: last command is zero velocity ({v})')
        r.check((cw & 0x000F) != 0x000F, f'node {n}: last controlword disables the drive (0x{cw:04X} is not Enable Operation)')
        fb = tpdo1(frames, n)
        if r.check(bool(fb), f'node {n}: drive feedback recorded'):
            _, sw, vel = fb[-1]
            r.check(not operation_enabled(sw) and vel == 0,
                    f'node {n}: last TPDO1 shows it disabled and still (sw=0x{sw:04X}, v={vel})')
    return r.done()


ENABLE_OPERATION = 0x000F


def cmd_command_rate(a, frames):
    r = Report()
    allowed = int(1000.0 / a.period_ms * 1.1) + 5
    for n in a.nodes:
        times = [t for t, i, d in frames
                 if i == RPDO1 + n and len(d) >= 2 and struct.unpack_from('<H', d)[0] == ENABLE_OPERATION]
        busiest, lo = 0, 0
        for hi, t in enumerate(times):  # sliding 1 s window ending at each frame
            while times[lo] <= t - 1.0:
                lo += 1
            busiest = max(busiest, hi - lo + 1)
        r.check(len(times) > 0 and busiest <= allowed,
                f'node {n}: velocity commands at most {allowed} in any second (busiest second {busiest}, '
                f'{len(times)} in all, period {a.period_ms:g} ms)')
    return r.done()


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('command', choices=['frames', 'moving', 'enabled', 'master-loss', 'final-stop',
                                       'command-rate'])
    p.add_argument('log')
    p.add_argument('--nodes', default='1,2', type=lambda s: [int(x) for x in s.split(',')])
    p.add_argument('--master', type=int, default=127)
    p.add_argument('--timeout-ms', type=int, default=250, help='drives\' heartbeat consumer time-out')
    p.add_argument('--allowance-ms', type=int, default=250,
                   help='master-loss: consumer poll + TPDO period + emulated-guest scheduling')
    p.add_argument('--ramp-ms', type=int, default=500, help='master-loss: quick-stop ramp to zero')
    p.add_argument('--require-motion', action='store_true')
    p.add_argument('--period-ms', type=float, default=10.0, help='command-rate: the servo period')
    a = p.parse_args()
    frames = load(a.log)
    a.dropped = dropped_frames(a.log)
    return {'frames': cmd_frames, 'moving': cmd_moving, 'enabled': cmd_enabled, 'master-loss': cmd_master_loss,
            'final-stop': cmd_final_stop, 'command-rate': cmd_command_rate}[a.command](a, frames)


if __name__ == '__main__':
    sys.exit(main())
