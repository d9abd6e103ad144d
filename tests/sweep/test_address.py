"""``--scheduler``: malformed addresses and non-Dask listeners are one line, exit 2 (issue 21
item 9; before: 53-line tracebacks, or a 3 EiB frame Dask tried to allocate)."""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from tests.sweep.helpers import write_sweep

from shellguide.cli import main
from shellguide.sweep.address import SchedulerAddressError, check_scheduler


@pytest.fixture
def listener() -> Iterator[tuple[socket.socket, list[bytes]]]:
    """A TCP listener on loopback that is not Dask: it sends each accepted peer ``greeting[0]``
    (nothing when empty) and keeps the connection open until the test ends."""
    server = socket.create_server(("127.0.0.1", 0))
    greeting = [b""]
    held: list[socket.socket] = []
    stop = threading.Event()

    def serve() -> None:
        server.settimeout(0.1)
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            if greeting[0]:
                conn.sendall(greeting[0])
            held.append(conn)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield server, greeting
    stop.set()
    thread.join()
    for conn in held:
        conn.close()
    server.close()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(
    ("address", "needle"),
    [
        ("tcp://", "no host"),
        ("tcp://host:notaport", "expected tcp://HOST:PORT (Port could not be cast"),
        ("tcp://[::1", "expected tcp://HOST:PORT (Invalid IPv6 URL)"),
        ("tls://head:8786", "TLS addresses need a Dask security configuration"),
        ("127.0.0.1:8786", "expected tcp://HOST:PORT"),
        ("tcp://no-such-host.invalid:8786", "cannot resolve host 'no-such-host.invalid'"),
        ("tcp://127.0.0.1:99999", "Port out of range"),
    ],
)
def test_bad_scheduler_address_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str, needle: str
) -> None:
    sweep = write_sweep(tmp_path, {"method": ["dls"]})
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert f"--scheduler {address!r}" in err and needle in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists()  # checked before anything is written


def test_nothing_listening_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = write_sweep(tmp_path, {"method": ["dls"]})
    address = f"tcp://127.0.0.1:{_free_port()}"
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert "cannot connect to 127.0.0.1:" in err and "dask scheduler" in err
    assert len(err.strip().splitlines()) == 1


def test_non_dask_listener_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], listener: tuple[socket.socket, list[bytes]]
) -> None:
    """An SSH-like server: its first 8 bytes read as a frame length are ~3.6 EiB."""
    server, greeting = listener
    greeting[0] = b"SSH-2.0-OpenSSH_9.6\r\n"
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    sweep = write_sweep(tmp_path, {"method": ["dls"]})
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert "does not speak Dask's protocol" in err and len(err.strip().splitlines()) == 1


def test_silent_listener_times_out(listener: tuple[socket.socket, list[bytes]]) -> None:
    server, _ = listener
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    with pytest.raises(SchedulerAddressError, match="no Dask scheduler answered"):
        check_scheduler(address, timeout=0.5)


def test_a_real_scheduler_passes_the_probe() -> None:
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=0, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=":0"
    ) as cluster:
        host_port = cluster.scheduler_address.removeprefix("tcp://")
        assert check_scheduler(cluster.scheduler_address) == f"tcp://{host_port}"
