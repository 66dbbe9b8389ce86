#!/usr/bin/env python3
"""The SAVGS pitch supervisor as your own ECU, in Python.

The paper's supervisory pitch controller (block A of eq. 21b, the blend f of
eq. 21a, Sat A) taking the supervisor's place in a savgs run, over
iceoryx2's Python API. It needs nothing beyond the `iceoryx2` package
(scripts/setup installs the pinned wheel into .venv/) and the standard
library.

    terminal 1:  target/release/savgs run --external supervisor --suspension savgs-offset
    terminal 2:  .venv/bin/python examples/python/supervisor.py runs/<time>/savgs-offset/external-supervisor.json

savgs prints the second line for you. The join file it names holds the run
id, the run's iceoryx2 domain, every service with its settings, and the
case's parameters (docs/external-ecu.md). The arithmetic below is the Rust
supervisor's (processes/supervisor/src/lib.rs), operation for operation, so
that a lock-step run is bit-identical to savgs's own.

Exit codes: 0 the run finished (or savgs said stop), 1 refused, failed or
lost the plant, 2 a bad command line or join file.
"""

import argparse
import ctypes
import json
import math
import os
import signal
import sys
import time
from pathlib import Path

# The generated sample module: from PYTHONPATH if it has one, else this checkout's.
sys.path.append(str(Path(__file__).resolve().parents[2] / "python"))

import iceoryx2 as iox  # noqa: E402
from savgs import samples as S  # noqa: E402

ME = "supervisor.py"
# Longest single wait: bounds how late a stop request is seen.
SLICE_S = 0.05
# Status is published on every state change and every this many steps.
STATUS_EVERY = 100
# How long a failing process keeps its status port open after reporting.
FAIL_LINGER_S = 0.5
# How long to wait for the orchestrator's hello: as long as savgs waits for
# this process to report ready (sim.startup_timeout_ms, 20 s by default); 5 s
# was too short on a slow 2-vCPU host while other runs shared it.
HELLO_WAIT_S = 20.0
U64_MAX = (1 << 64) - 1


class Refused(Exception):
    """The run and this process do not speak the same protocol."""


class Failed(Exception):
    """The run went wrong; `code` is the ErrorCode reported."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


# --- the pure controller (no I/O, no clock) -------------------------------


def blend(theta, theta_off, ax, ax_th1, ax_th2):
    """Eq. (21a): f = (theta + theta_off)/2 + (theta - theta_off)/pi * atan(a_x,th1 (a_x - a_x,th2))."""
    return (theta + theta_off) / 2.0 + (theta - theta_off) / math.pi * math.atan(ax_th1 * (ax - ax_th2))


class PitchPid:
    """Block A for one axle, eq. (21b): delta = Kp e + Ki int(e) + Kd de/dt, de/dt = -dPsi/dt."""

    def __init__(self, gains):
        self.kp = gains["kp"]
        self.ki = gains["ki"]
        self.kd = gains["kd"]
        self.integral = 0.0

    def step(self, error, error_rate, dt):
        self.integral += error * dt
        return self.kp * error + self.ki * self.integral + self.kd * error_rate


class Supervisor:
    """For each corner: block A, the blend f, Sat A (paper Fig. 10)."""

    def __init__(self, cfg, dt_s):
        self.pitch_reference = cfg["pitch_reference_rad"]
        self.theta_off = cfg["theta_offset_rad"] if cfg["offset"] else 0.0
        self.theta_max = cfg["theta_max_rad"]
        self.ax_th1 = cfg["ax_th1_s2_per_m"]
        self.ax_th2 = cfg["ax_th2_mps2"]
        self.abs_ax = cfg["blend_uses_abs_ax"]
        self.tau = cfg["ax_filter_s"]
        self.front = PitchPid(cfg["front"])
        self.rear = PitchPid(cfg["rear"])
        self.dt = dt_s
        self.ax_filtered = None

    def filter_ax(self, ax):
        """The a_x the blend reads: first-order low-pass, exact for a zero-order-hold input."""
        if self.tau <= 0.0:
            return ax
        if self.ax_filtered is None:
            x = ax
        else:
            x = self.ax_filtered
            x = x + (1.0 - math.exp(-self.dt / self.tau)) * (ax - x)
        self.ax_filtered = x
        return x

    def step(self, plant, out):
        """One period: fills out.reference_rad, blend_rad, delta_rad from a PlantSample.

        The front takes +delta and the rear -delta of its own block A.
        """
        error = self.pitch_reference - plant.chassis.pitch_rad
        error_rate = -plant.chassis.pitch_rate_rad_s
        delta_front = self.front.step(error, error_rate, self.dt)
        delta_rear = -self.rear.step(error, error_rate, self.dt)
        ax = self.filter_ax(plant.chassis.ax_mps2)
        if self.abs_ax:
            ax = abs(ax)
        for i in range(4):
            theta = plant.link_angle_rad[i]
            f = blend(theta, self.theta_off, ax, self.ax_th1, self.ax_th2)
            delta = delta_front if i in (S.CORNER_FL, S.CORNER_FR) else delta_rear
            out.blend_rad[i] = f
            out.delta_rad[i] = delta
            # Sat A, as Rust's f64::clamp.
            r = f + delta
            if r < 0.0:
                r = 0.0
            if r > self.theta_max:
                r = self.theta_max
            out.reference_rad[i] = r


# --- the process around it --------------------------------------------------

STOP = {"signal": False}


def on_signal(_signo, _frame):
    STOP["signal"] = True


def our_hello(incarnation):
    h = S.HelloSample()
    h.protocol_version = S.PROTOCOL_VERSION
    h.sender = S.SenderId.SUPERVISOR
    h.incarnation = incarnation
    h.pid = os.getpid()
    h.header_size = ctypes.sizeof(S.Header)
    h.plant_sample_size = ctypes.sizeof(S.PlantSample)
    h.drive_sample_size = ctypes.sizeof(S.DriveSample)
    h.reference_sample_size = ctypes.sizeof(S.ReferenceSample)
    h.status_sample_size = ctypes.sizeof(S.StatusSample)
    h.control_sample_size = ctypes.sizeof(S.ControlSample)
    return h


def mismatches(theirs, ours):
    """What differs between the run's hello and ours, naming both values."""
    out = []
    if theirs.protocol_version != ours.protocol_version:
        out.append(f"protocol version {ours.protocol_version} here, {theirs.protocol_version} in savgs")
    for name, field in (
        ("Header", "header_size"),
        ("PlantSample", "plant_sample_size"),
        ("DriveSample", "drive_sample_size"),
        ("ReferenceSample", "reference_sample_size"),
        ("StatusSample", "status_sample_size"),
        ("ControlSample", "control_sample_size"),
    ):
        a, b = getattr(ours, field), getattr(theirs, field)
        if a != b:
            out.append(f"{name} {a} bytes here, {b} bytes in savgs")
    return out


def copy_of(sample, cls):
    """The payload copied out of shared memory (it is small; the slot is freed at once)."""
    return cls.from_buffer_copy(ctypes.string_at(sample.payload_ptr, ctypes.sizeof(cls)))


class Ecu:
    """The supervisor's ports on the run's services, opened as savgs's own processes open them."""

    def __init__(self, join):
        self.join = join
        self.incarnation = join["incarnation"]
        self.sender = S.SenderId.SUPERVISOR
        iox.set_log_level_from_env_or(iox.LogLevel.Error)
        config = iox.config.global_config()
        config.global_cfg.prefix = iox.FileName.new(join["domain"]["shm_prefix"])
        config.global_cfg.root_path = iox.Path.new(join["domain"]["root_path"])
        self.node = (
            iox.NodeBuilder.new()
            .name(iox.NodeName.new(join["node"]))
            .config(config)
            .signal_handling_mode(iox.SignalHandlingMode.Disabled)
            .create(iox.ServiceType.Ipc)
        )
        svc = join["services"]
        # The handshake first: its layout never changes.
        hello = self.pubsub(svc["hello"], S.HelloSample)
        self.hello_tx = hello.publisher_builder().create()
        self.hello_tx.send_copy(our_hello(self.incarnation))
        self.hello_rx = hello.subscriber_builder().buffer_size(64).create()
        self.check_hello()

        self.plant_rx = self.pubsub(svc["plant_state"], S.PlantSample).subscriber_builder().buffer_size(64).create()
        self.ref_tx = self.pubsub(svc["reference"], S.ReferenceSample).publisher_builder().create()
        self.status_tx = self.pubsub(svc["status"], S.StatusSample).publisher_builder().create()
        self.control_rx = self.pubsub(svc["control"], S.ControlSample).subscriber_builder().buffer_size(16).create()
        self.status_note = self.event(svc["status_event"]).notifier_builder().create()
        self.wake = self.event(svc["wake"])
        self.wake_wait = self.wake.listener_builder().create()
        self.inbox = self.event(svc["inbox"]).notifier_builder().create()
        # With no delay the drives wait for the reference within the step.
        self.wake_drives = self.wake.notifier_builder().create() if join["supervisor_delay_steps"] == 0 else None

        self.status = S.StatusSample()
        self.status.header.protocol_version = S.PROTOCOL_VERSION
        self.status.header.sender = self.sender
        self.status.header.incarnation = self.incarnation
        self.status.last_step = U64_MAX
        self.started = False
        self.stopped = False
        self.last_step = None
        self.timed_out = False

    def pubsub(self, s, cls):
        d = self.join["service_defaults"]
        try:
            return (
                self.node.service_builder(iox.ServiceName.new(s["name"]))
                .publish_subscribe(cls)
                .max_publishers(s["max_publishers"])
                .max_subscribers(s["max_subscribers"])
                .max_nodes(d["max_nodes"])
                .subscriber_max_buffer_size(d["subscriber_max_buffer_size"])
                .subscriber_max_borrowed_samples(d["subscriber_max_borrowed_samples"])
                .history_size(s["history_size"])
                .enable_safe_overflow(d["enable_safe_overflow"])
                .open_or_create()
            )
        except Exception as e:
            if ctypes.sizeof(cls) != s["payload_size"]:
                raise Refused(f"{cls.__name__} is {ctypes.sizeof(cls)} bytes here, {s['payload_size']} bytes in savgs (iceoryx2: {e!r})")
            raise Failed(S.ErrorCode.IPC, f"cannot open the service {s['name']}: {e!r}")

    def event(self, s):
        d = self.join["service_defaults"]
        try:
            return (
                self.node.service_builder(iox.ServiceName.new(s["name"]))
                .event()
                .max_notifiers(s["max_notifiers"])
                .max_listeners(s["max_listeners"])
                .max_nodes(d["max_nodes"])
                .event_id_max_value(d["event_id_max_value"])
                .open_or_create()
            )
        except Exception as e:
            raise Failed(S.ErrorCode.IPC, f"cannot open the event service {s['name']}: {e!r}")

    def check_hello(self):
        """Reads the orchestrator's hello and refuses a run of another protocol."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < HELLO_WAIT_S:
            while True:
                s = self.hello_rx.receive()
                if s is None:
                    break
                h = copy_of(s, S.HelloSample)
                s.delete()
                if h.sender == S.SenderId.ORCHESTRATOR:
                    diff = mismatches(h, our_hello(self.incarnation))
                    if diff:
                        # The orchestrator reads our hello and refuses us too.
                        time.sleep(FAIL_LINGER_S)
                        raise Refused(", ".join(diff))
                    return
            time.sleep(0.01)
        raise Failed(S.ErrorCode.IPC, f"no hello from savgs within {HELLO_WAIT_S} s: is run {self.join['run_id']} still waiting?")

    def publish_status(self):
        self.status.header.send_time_ns = time.time_ns()
        self.status_tx.send_copy(self.status)
        self.status_note.notify_with_custom_event_id(iox.EventId.new(S.EVENT_ID_STATUS))

    def set_state(self, state):
        self.status.state = state
        self.publish_status()

    def fail(self, code):
        self.status.state = S.ProcessState.FAILED
        self.status.error_code = code
        try:
            self.publish_status()
            time.sleep(FAIL_LINGER_S)
        except Exception:
            pass

    def poll_control(self):
        while True:
            s = self.control_rx.receive()
            if s is None:
                break
            c = copy_of(s, S.ControlSample)
            s.delete()
            if c.command == S.Command.START:
                self.started = True
            elif c.command == S.Command.STOP:
                self.stopped = True
        return self.stopped or STOP["signal"]

    def wait(self, seconds):
        """Sleeps on the plant's wake-up; True if woken by an event."""
        try:
            return len(self.wake_wait.timed_wait(iox.Duration.from_secs_f64(seconds))) > 0
        except Exception:
            # A signal ends the wait; the caller checks the stop flag.
            return False

    def take(self):
        """The newest plant sample not yet answered (older ones skipped count as stale)."""
        newest = None
        while True:
            s = self.plant_rx.receive()
            if s is None:
                break
            p = copy_of(s, S.PlantSample)
            s.delete()
            if self.last_step is None or p.header.step > self.last_step:
                if newest is not None:
                    self.status.stale_samples += 1
                newest = p
        if newest is not None and self.timed_out:
            self.status.unnotified_samples += 1
        self.timed_out = False
        return newest

    def run(self, model):
        j = self.join
        realtime = j["mode"] == "realtime"
        # In real time never sleep past one period (iceoryx2 events can be lost).
        slice_s = min(j["dt_s"], SLICE_S) if realtime else SLICE_S
        startup = j["startup_timeout_s"]
        plant_deadline = j["lockstep_deadline_s"] * 4 + 1.0
        self.set_state(S.ProcessState.READY)
        t0 = time.monotonic()
        while not self.started:
            if self.poll_control():
                return self.finish()
            if self.started or self.plant_rx.has_samples():
                break
            if time.monotonic() - t0 > startup:
                raise Failed(S.ErrorCode.PLANT_LOST, f"no Start within startup_timeout_ms = {startup * 1e3:g}")
            self.wait(slice_s)
        self.set_state(S.ProcessState.RUNNING)
        last_plant = time.monotonic()
        out = S.ReferenceSample()
        out.header.protocol_version = S.PROTOCOL_VERSION
        out.header.sender = self.sender
        out.header.incarnation = self.incarnation
        steps = j["steps"]
        while True:
            plant = self.take()
            if plant is not None:
                if plant.header.protocol_version != S.PROTOCOL_VERSION:
                    raise Refused(f"protocol version {S.PROTOCOL_VERSION} here, {plant.header.protocol_version} in the plant's samples")
                model.step(plant, out)
                out.header.step = plant.header.step
                out.header.sim_time_s = plant.header.sim_time_s
                out.header.send_time_ns = time.time_ns()
                self.ref_tx.send_copy(out)
                if self.wake_drives is not None:
                    self.wake_drives.notify_with_custom_event_id(iox.EventId.new(S.EVENT_ID_SAMPLE))
                self.inbox.notify_with_custom_event_id(iox.EventId.new(S.EVENT_ID_SAMPLE))
                k = plant.header.step
                self.last_step = k
                last_plant = time.monotonic()
                st = self.status
                st.last_step = k
                st.steps_done += 1
                st.header.step = k
                st.header.sim_time_s = plant.header.sim_time_s
                if k % STATUS_EVERY == 0:
                    self.publish_status()
                if k >= steps:
                    return self.finish(linger=True)
                continue
            limit = startup if self.last_step is None else plant_deadline
            waited = time.monotonic() - last_plant
            if waited > limit:
                raise Failed(S.ErrorCode.PLANT_LOST, f"no plant sample for {waited:.1f} s (last step {self.last_step})")
            self.timed_out = not self.wait(min(slice_s, limit - waited))
            if self.poll_control():
                return self.finish()

    def finish(self, linger=False):
        """Reports Finished; after the last step, keeps the ports open until savgs says Stop."""
        self.set_state(S.ProcessState.FINISHED)
        if linger:
            t0 = time.monotonic()
            while time.monotonic() - t0 < self.join["startup_timeout_s"] and not self.poll_control():
                self.wait(SLICE_S)
        return 0


def main():
    ap = argparse.ArgumentParser(description="The SAVGS pitch supervisor as an external ECU (see docs/external-ecu.md).")
    ap.add_argument("join_file", help="the join file savgs printed (<case>/external-supervisor.json)")
    args = ap.parse_args()
    try:
        join = json.loads(Path(args.join_file).read_text())
        if join["role"] != "supervisor":
            print(f"{ME}: {args.join_file}: the join file is for the {join['role']}, not the supervisor", file=sys.stderr)
            return 2
        cfg = join["supervisor"]
        model = Supervisor(cfg, join["dt_s"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"{ME}: {args.join_file}: not a savgs join file: {e!r}", file=sys.stderr)
        return 2
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    ecu = None
    try:
        ecu = Ecu(join)
        print(f"{ME}: joined run {join['run_id']} as the supervisor (case {join['case']}, {join['mode']}, {join['steps']} steps)", file=sys.stderr)
        code = ecu.run(model)
        print(f"{ME}: finished: {ecu.status.steps_done} plant samples answered, last step {ecu.last_step}", file=sys.stderr)
        return code
    except Refused as e:
        print(
            f"{ME}: refused by run {join['run_id']}: {e}; regenerate python/savgs/samples.py "
            "from the same savgs build (cargo run --release -p savgs-ipc-types --bin savgs-gen-samples)",
            file=sys.stderr,
        )
        if ecu is not None:
            ecu.fail(S.ErrorCode.PROTOCOL)
        return 1
    except Failed as e:
        print(f"{ME}: {e}", file=sys.stderr)
        if ecu is not None:
            ecu.fail(e.code)
        return 1


if __name__ == "__main__":
    sys.exit(main())
