"""The live log as MCAP (``--log run.mcap``): compact, crash-safe, opened by Foxglove, replayed
by ``shellguide view run.mcap``.

One MCAP file (https://mcap.dev, the ``mcap`` package) holds a metadata record ``shellguide``
(the robot file, the rate) and one JSON message per tick on the topic ``/shellguide/tick``
(schema ``shellguide.LiveTick``, a JSON Schema listing the columns): an object with every
column of the CSV log (:mod:`shellguide.live.csvlog`; a NaN is ``null``), its log time the
tick's time. Records are not chunked and are written every ``log_flush`` s, so a killed run
leaves every tick up to its last flush: :func:`read_ticks` stops at a truncated last record
(a file without its closing summary is still read). :func:`export_csv` writes the CSV log
from it; :func:`shellguide.view.data.load_live_replay` is what ``view`` replays.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import IO, Any, cast

from shellguide.live.csvlog import TickLog
from shellguide.model.robot import Robot

__all__ = ["TOPIC", "McapLog", "export_csv", "read_ticks"]

#: The topic of the per-tick messages.
TOPIC = "/shellguide/tick"


class _Pending:
    """The stream the MCAP writer writes to: bytes kept until the log's next flush."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.total = 0

    def write(self, data: bytes) -> int:
        self.parts.append(bytes(data))
        self.total += len(data)
        return len(data)

    def tell(self) -> int:
        return self.total

    def flush(self) -> None:
        pass

    def take(self) -> bytes:
        out = b"".join(self.parts)
        self.parts.clear()
        return out


class McapLog(TickLog):
    """:class:`TickLog`'s rows as MCAP messages (same columns, same flushing).

    Parameters
    ----------
    path, robot, flush_interval
        As for :class:`TickLog`.
    rate
        The loop's rate (Hz), kept in the metadata.
    """

    def __init__(self, path: str | Path, robot: Robot, flush_interval: float, rate: float) -> None:
        from mcap.writer import CompressionType, Writer

        self._columns(path, robot, flush_interval)
        flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0)
        self._fd = os.open(self.path, flags, 0o666)
        self._stream = _Pending()
        self._writer = Writer(
            cast(IO[Any], self._stream), use_chunking=False, compression=CompressionType.NONE
        )
        self._writer.start(profile="", library="shellguide")
        source = str(Path(robot.source).resolve()) if robot.source is not None else ""
        self._writer.add_metadata("shellguide", {"robot": source, "rate_hz": f"{rate:g}"})
        schema = {"type": "object", "properties": {c: {} for c in self.columns}}
        sid = self._writer.register_schema(
            "shellguide.LiveTick", "jsonschema", json.dumps(schema).encode()
        )
        self._channel = self._writer.register_channel(TOPIC, "json", sid)
        self._pending = []
        self.flush(0.0)

    def _emit(self, values: list[float], solver: str, active_limits: str) -> None:
        row: dict[str, Any] = {
            c: (None if not math.isfinite(v) else v)
            for c, v in zip(self.columns, values, strict=False)
        }
        row["solver"], row["active_limits"] = solver, active_limits
        stamp = max(0, round(values[0] * 1e9))
        data = json.dumps(row, separators=(",", ":")).encode()
        self._writer.add_message(self._channel, stamp, data, stamp, self.rows)
        self.rows += 1

    def flush(self, now: float) -> None:
        """Write the records made since the last flush."""
        if self._fd is None:
            return
        data = memoryview(self._stream.take())
        while data:
            data = data[os.write(self._fd, data) :]
        self._last_flush = now

    def close(self) -> None:
        """Finish the file (its summary and footer) and close it (safe to call twice)."""
        if self._fd is None:
            return
        self._writer.finish()  # type: ignore[no-untyped-call]
        self.flush(math.inf)
        os.fsync(self._fd)
        os.close(self._fd)
        self._fd = None


def read_ticks(path: str | Path) -> tuple[dict[str, str], list[dict[str, Any]]]:
    """The metadata and the tick rows of a live MCAP log (a truncated tail is ignored)."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Metadata
    from mcap.stream_reader import StreamReader

    meta: dict[str, str] = {}
    rows: list[dict[str, Any]] = []
    channels: set[int] = set()
    with open(path, "rb") as fh:
        try:
            for record in StreamReader(fh).records:
                if isinstance(record, Metadata) and record.name == "shellguide":
                    meta = dict(record.metadata)
                elif isinstance(record, Channel) and record.topic == TOPIC:
                    channels.add(record.id)
                elif isinstance(record, Message) and record.channel_id in channels:
                    rows.append(json.loads(record.data))
        except (McapError, EOFError, ValueError, OSError):  # a killed run: what was flushed
            pass
    return meta, rows


def export_csv(mcap_path: str | Path, csv_path: str | Path) -> int:
    """Write the CSV log of a live MCAP log (no padding lines); the number of rows."""
    _, rows = read_ticks(mcap_path)
    if not rows:
        raise ValueError(f"{mcap_path}: no tick messages on {TOPIC}")
    columns = list(rows[0])
    with open(csv_path, "w") as fh:
        fh.write(",".join(columns) + "\n")
        for r in rows:
            cells = (
                "nan" if r[c] is None else f"{r[c]:.9g}" if isinstance(r[c], float) else str(r[c])
                for c in columns
            )
            fh.write(",".join(cells) + "\n")
    return len(rows)
