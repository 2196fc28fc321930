"""TLS with client certificates and access control, with the shipped config/zenoh/ examples and throwaway
certificates made by openssl (the README's recipe), over real Zenoh on loopback."""

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import zenoh

from clients.api import NoReply, NpstClient, free_local_endpoint
from service.config import DaemonConfig
from service.daemon import Daemon
from tests.helpers import REPO

ROOT = REPO
EXAMPLES = ROOT / "config" / "zenoh"

pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="openssl is needed to make certificates")


def openssl(*args: str, cwd: Path) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=30)


def make_ca(name: str, folder: Path) -> None:
    openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
            "-keyout", f"{name}.key", "-out", f"{name}.pem", "-days", "1", "-subj", f"/CN={name}", cwd=folder)


def make_certificate(name: str, ca: str, usage: str, folder: Path) -> None:
    (folder / f"{name}.ext").write_text(f"subjectAltName=DNS:localhost,IP:127.0.0.1\nextendedKeyUsage={usage}\n"
                                        "basicConstraints=CA:FALSE\n")
    openssl("req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout", f"{name}.key",
            "-out", f"{name}.csr", "-subj", f"/CN={name}", cwd=folder)
    openssl("x509", "-req", "-in", f"{name}.csr", "-CA", f"{ca}.pem", "-CAkey", f"{ca}.key", "-CAcreateserial",
            "-out", f"{name}.pem", "-days", "1", "-extfile", f"{name}.ext", cwd=folder)


@pytest.fixture(scope="module")
def secure(tmp_path_factory):
    """Certificates, the shipped example configs pointed at them and at a free port, and a daemon."""
    folder = tmp_path_factory.mktemp("certs")
    make_ca("ca", folder)
    make_ca("rogue", folder)
    make_certificate("daemon", "ca", "serverAuth", folder)
    make_certificate("operator", "ca", "clientAuth", folder)
    make_certificate("observer", "ca", "clientAuth", folder)
    make_certificate("operator-forged", "rogue", "clientAuth", folder)  # right name, wrong CA
    port = free_local_endpoint().rsplit(":", 1)[1]

    def example(name: str, **replace: str) -> str:
        text = (EXAMPLES / f"{name}.json5").read_text()
        text = text.replace("config/zenoh/certs/", f"{folder}/").replace("localhost:7447", f"localhost:{port}")
        for old, new in replace.items():
            text = text.replace(old, new)
        path = folder / f"{name}-{len(list(folder.iterdir()))}.json5"
        path.write_text(text)
        return str(path)

    config = DaemonConfig()
    config.recording.enabled = False
    config.policy.styles = []
    config.zenoh.config_file = example("secure-daemon")
    daemon = Daemon(config)
    daemon.start()
    yield daemon, example, port
    daemon.stop()


def open_client(config_file: str) -> NpstClient | None:
    """A client session, or None when Zenoh refuses to open it (it could not connect)."""
    try:
        return NpstClient(zenoh_config=config_file)
    except zenoh.ZError:
        return None


def try_to_command(client: NpstClient | None) -> None:
    if client is None:
        return
    with client:
        client.become_operator("intruder")
        for _ in range(20):
            client.send([0.5, 0.2, 0.45])
            time.sleep(0.005)
        with pytest.raises(NoReply):
            client.style(strength=0.25, timeout=0.5)


def test_the_operator_commands_and_switches_the_style_over_mtls(secure):
    daemon, example, _ = secure
    with NpstClient(zenoh_config=example("secure-operator")) as operator:
        operator.wait_for_daemon(15.0)
        operator.become_operator("op")
        before = daemon.mode.inbox.accepted
        for _ in range(10):
            operator.send([0.5, 0.0, 0.45])
            time.sleep(0.005)
        deadline = time.monotonic() + 3.0
        while daemon.mode.inbox.accepted < before + 10 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert daemon.mode.inbox.accepted == before + 10
        assert operator.state(timeout=2.0)["accepted"] >= before
        assert operator.style(strength=0.5)["strength"] == 0.5


def test_an_observer_reads_state_but_cannot_command_or_switch(secure):
    daemon, example, _ = secure
    before, strength = daemon.mode.inbox.accepted, daemon.mode.stage.state.strength
    with NpstClient(zenoh_config=example("secure-observer")) as observer:
        observer.wait_for_daemon(15.0)
        assert observer.state(timeout=2.0)["mode"] == "teleop"
    try_to_command(NpstClient(zenoh_config=example("secure-observer")))
    time.sleep(0.3)
    assert daemon.mode.inbox.accepted == before and daemon.mode.inbox.rejected == 0
    assert daemon.mode.stage.state.strength == strength
    assert daemon.mode.inbox.operator_count == 0  # its operator token was not let in either


@pytest.mark.parametrize("variant", ["no client certificate", "certificate of another CA", "plain tcp"])
def test_clients_without_valid_credentials_get_nothing_accepted(secure, variant):
    daemon, example, port = secure
    before, strength = daemon.mode.inbox.accepted, daemon.mode.stage.state.strength
    if variant == "no client certificate":
        path = example("secure-operator", **{'connect_certificate: "': '// "', 'connect_private_key: "': '// "'})
    elif variant == "certificate of another CA":
        path = example("secure-operator", **{"/operator.": "/operator-forged."})
    else:
        path = example("secure-operator", **{f"tls/localhost:{port}": f"tcp/127.0.0.1:{port}"})
    assert open_client(path) is None  # the daemon refuses the link, so the session cannot open
    time.sleep(0.3)
    assert daemon.mode.inbox.accepted == before and daemon.mode.inbox.rejected == 0
    assert daemon.mode.stage.state.strength == strength


def test_cli_clients_take_the_zenoh_config(secure):
    _, example, _ = secure
    observer = subprocess.run([sys.executable, "-m", "clients.cli", "style", "calm", "--timeout", "1",
                               "--zenoh-config", example("secure-observer")], capture_output=True, text=True,
                              timeout=60, cwd=ROOT)
    assert observer.returncode == 1 and "no reply" in observer.stderr
