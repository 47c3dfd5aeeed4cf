#!/usr/bin/env python3
"""crane-runtime as a systemd Type=notify service: it must send READY=1 after its first healthy scan
cycle, WATCHDOG=1 at least every WatchdogSec/2 of a healthy run, and a STATUS naming the phase.
Runs the real binary on the in-memory CAN port with NOTIFY_SOCKET pointing at a datagram socket
bound here (an abstract-namespace address, as systemd uses), like the service manager would.

Usage: test_runtime_notify.py CRANE_RUNTIME RUNTIME_INI
"""
import os
import socket
import subprocess
import sys
import time

exe, ini = sys.argv[1], sys.argv[2]
name = "\0crane-notify-test-%d" % os.getpid()
sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
sock.bind(name)
sock.settimeout(0.2)
period, cycles, wd_usec = 0.01, 300, 200_000  # 3 s run, WatchdogSec = 0.2 s
env = dict(os.environ, NOTIFY_SOCKET="@" + name[1:], WATCHDOG_USEC=str(wd_usec))
env.pop("WATCHDOG_PID", None)
t0 = time.monotonic()
proc = subprocess.Popen([exe, "--config", ini, "--interface", "memory", "--no-lcm", "--cycles", str(cycles),
                         "--timebase", "realtime", "--period", str(period), "--quiet"], env=env)
msgs = []
while proc.poll() is None or True:
    try:
        data = sock.recv(4096)
        msgs.append((time.monotonic() - t0, data.decode()))
    except socket.timeout:
        if proc.poll() is not None:
            break
rc = proc.wait()
kinds = [m for _, m in msgs]
ready = [t for t, m in msgs if m == "READY=1"]
pets = [t for t, m in msgs if m == "WATCHDOG=1"]
status = [m for m in kinds if m.startswith("STATUS=")]
fail = []
if rc != 0:
    fail.append("exit status %d" % rc)
if len(ready) != 1:
    fail.append("READY=1 sent %d times" % len(ready))
if len(pets) < 5:
    fail.append("only %d WATCHDOG=1 in a %g s run" % (len(pets), cycles * period))
gaps = [b - a for a, b in zip(pets, pets[1:])]
if gaps and max(gaps) > wd_usec * 1e-6:
    fail.append("watchdog gap %.3f s longer than WatchdogSec %.3f s" % (max(gaps), wd_usec * 1e-6))
if ready and pets and pets[0] < ready[0]:
    fail.append("WATCHDOG before READY")
if "STATUS=WAIT_HANDOVER" not in status:
    fail.append("no STATUS=WAIT_HANDOVER (the phase at start-up)")
print("notify: %d messages, READY at %s s, %d watchdog pets, max gap %s s, status %s" % (
    len(msgs), ["%.3f" % t for t in ready], len(pets), "%.3f" % max(gaps) if gaps else "-", status[:3]))
for f in fail:
    print("FAIL:", f)
sys.exit(1 if fail else 0)
