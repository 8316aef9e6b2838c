#!/usr/bin/env python3
"""Prints N free loopback TCP ports, space separated, none of them in the
kernel's local (ephemeral) port range: a daemon connecting to a port of that
range while no head listens can be given that very port as its own source
and connect to itself (docs/wall.md, "Ports"). Ports are picked at random
below the range (10000 up) and checked by binding them.

    free_ports.py N
"""
import random
import socket
import sys


def local_range():
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            lo, hi = (int(x) for x in f.read().split())
            return lo, hi
    except (OSError, ValueError):
        return 32768, 60999


def free_ports(n):
    lo, hi = local_range()
    candidates = list(range(10000, lo)) if lo > 11000 else list(range(hi + 1, 65536))
    random.shuffle(candidates)
    ports, held = [], []
    for p in candidates:
        s = socket.socket()
        try:
            s.bind(("127.0.0.1", p))
        except OSError:
            s.close()
            continue
        held.append(s)  # held until all are found, so no two are the same
        ports.append(p)
        if len(ports) == n:
            break
    for s in held:
        s.close()
    if len(ports) < n:
        sys.exit(f"free_ports.py: found only {len(ports)} free ports outside {lo}-{hi}")
    return ports


if __name__ == "__main__":
    if len(sys.argv) != 2 or not sys.argv[1].isdigit():
        sys.exit("usage: free_ports.py N")
    print(*free_ports(int(sys.argv[1])))
