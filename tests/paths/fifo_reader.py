"""Reads a FIFO for tests/paths/paths.sh without a race: opens it at once
(non-blocking, so no writer is needed yet), says so by creating READY, then
reads until the writer closes, or only LIMIT bytes and closes its end.
Usage: fifo_reader.py FIFO OUT READY [LIMIT]"""
import os
import select
import sys
import time

fifo, out, ready = sys.argv[1:4]
limit = int(sys.argv[4]) if len(sys.argv) > 4 else None
fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
open(ready, "w").close()
data = bytearray()
writer_seen = False
deadline = time.monotonic() + 30
while time.monotonic() < deadline and (limit is None or len(data) < limit):
    select.select([fd], [], [], 1)
    try:
        chunk = os.read(fd, 65536 if limit is None else limit - len(data))
    except BlockingIOError:
        continue
    if chunk:
        data += chunk
        writer_seen = True
    elif writer_seen:
        break  # the writer closed its end
    else:
        time.sleep(0.01)  # no writer yet: a FIFO without writers reads as empty
os.close(fd)
with open(out, "wb") as f:
    f.write(data)
