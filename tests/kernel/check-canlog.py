#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Self-test of guest/canlog.py on synthetic candump -L traces (no qemu): a
correct CANopen session passes; the same session with the master's RPDO on a
wrong COB-ID, a missing SDO answer, a drive that stops late, or commands
faster than the servo period fails."""
import os
import subprocess
import sys
import tempfile

CANLOG = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'guest', 'canlog.py')
NODES = (1, 2)
MASTER = 127


def le(v, n):
    return (v & ((1 << (8 * n)) - 1)).to_bytes(n, 'little').hex().upper()


def session(rpdo_base=0x200, answer_sdo=True, stop_delay_s=0.25, kill_at=2.0, final_disable=False,
            command_period_s=0.01):
    """A master at 0x77F driving nodes 1, 2 (a velocity command every
    command_period_s); killed at kill_at s (no frames after); the drives
    quick-stop stop_delay_s later. 10 ms steps."""
    out, t = [], 100.0
    def f(dt, ident, data):
        out.append(f'({t + dt:.6f}) vcan0 {ident:03X}#{data}')
    for n in NODES:
        f(0.0, 0x700 + n, '00')                               # boot-up
        f(0.001, 0x000, f'81{n:02X}')                         # NMT reset node
        f(0.002, 0x600 + n, '2B17100064000000')               # SDO write 0x1017:0
        if answer_sdo:
            f(0.003, 0x580 + n, '6017100000000000')
        f(0.004, 0x000, f'01{n:02X}')                         # NMT start
    for c in range(int(kill_at / command_period_s + 0.5)):
        for n in NODES:
            f(c * command_period_s, rpdo_base + n, le(0x000F, 2) + le(500, 4))
    step, k = 0.01, 0
    while k * step < kill_at + stop_delay_s + 1.0:
        now = k * step
        alive = now < kill_at
        stopped = now >= kill_at + stop_delay_s
        for n in NODES:
            sw = 0x0040 if stopped else 0x0027               # switch on disabled / op enabled
            f(now + 0.002, 0x180 + n, le(sw, 2) + le(0 if stopped else 500, 4))
            if final_disable and abs(now - kill_at) < step / 2:   # orderly stop: zero, shutdown
                f(now, rpdo_base + n, le(0x0006, 2) + le(0, 4))
        if alive and k % 5 == 0:
            f(now, 0x700 + MASTER, '05')
        if k % 10 == 0:
            for n in NODES:
                f(now + 0.003, 0x700 + n, '05')
        k += 1
    return '\n'.join(sorted(out, key=lambda s: float(s[1:s.index(')')]))) + '\n'


def run(cmd, trace):
    with tempfile.NamedTemporaryFile('w', suffix='.candump', delete=False) as tf:
        tf.write(trace)
    try:
        r = subprocess.run([sys.executable, CANLOG, cmd, tf.name, '--nodes', '1,2',
                            '--master', str(MASTER), '--timeout-ms', '250'],
                           capture_output=True, text=True)
        return r.returncode, r.stdout
    finally:
        os.unlink(tf.name)


failures = 0
def expect(what, cmd, trace, want_rc, text=None):
    global failures
    rc, out = run(cmd, trace)
    ok = rc == want_rc and (text is None or text in out)
    print(('PASS: ' if ok else 'FAIL: ') + what + f' (canlog {cmd} exit {rc})')
    if not ok:
        print(out)
        failures += 1

expect('a correct session passes the frame checks', 'frames', session(), 0)
# A wrong RPDO COB-ID (0x300+id): stray frames and no commands on 0x200+id.
expect('RPDO on a wrong COB-ID fails', 'frames', session(rpdo_base=0x300), 1, 'stray: 0x301, 0x302')
expect('an unanswered SDO fails', 'frames', session(answer_sdo=False), 1, '1 unanswered')
# Consumer time-out 250 ms + allowance 250 ms: 0.25 s passes, 0.8 s fails,
# 0.05 s (before the time-out could have fired) fails too.
expect('drives stopping at the heartbeat time-out pass', 'master-loss', session(), 0)
expect('drives stopping late fail', 'master-loss', session(stop_delay_s=0.8), 1, 'reacted within')
expect('drives stopping before the time-out fail', 'master-loss', session(stop_delay_s=0.05), 1,
       'kept running until')
# SIGTERM: the master's last RPDO must be zero velocity + not Enable Operation.
expect('an orderly stop passes final-stop', 'final-stop', session(final_disable=True), 0)
expect('a recording with frames dropped by candump fails final-stop', 'final-stop',
       session(final_disable=True) + "DROPCOUNT: dropped 2 CAN frames on 'vcan0' socket (total drops 2)\n", 1,
       'candump dropped 2 frames')
expect('a master that just vanished fails final-stop', 'final-stop', session(), 1,
       'last command is zero velocity (500)')
# Servo period 10 ms (canlog's default --period-ms): at most 1000/10 * 1.1 + 5 = 115 a second.
expect('commands at the servo period pass command-rate', 'command-rate', session(), 0, 'busiest second 100')
expect('commands every 2 ms fail command-rate', 'command-rate', session(command_period_s=0.002), 1,
       'busiest second 500')
sys.exit(1 if failures else 0)
