#!/usr/bin/python3
"""Generate tests/pil's constexpr scenario header from host_sim/scenarios/*.yaml.

Usage: gen_scenario_header.py OUT.hpp NAME=path.yaml [NAME=path.yaml ...]

Strict on purpose: every key of the YAML must be one this generator maps (or a documented
ignore), so that a scenario option the PIL image does not implement fails the build instead of
silently running a different experiment. Needs Debian's python3-yaml (toolchain/setup.sh).
"""
import sys

import yaml

# duration comes from the test; `path` chooses fj-sim's default path, and the PIL image always
# runs the firmware path (FirmwareLoop, CAN, simulated drives and encoders): run_pil.py compares
# it with fj-sim --path firmware.
IGNORED_TOP = {"name", "description", "duration_s", "path"}

# The `hardware` keys, in fj::sim::HardwareParams declaration order (designated initializers
# must follow it). Absent keys are left out, so the C++ defaults (hardware_defaults.hpp) apply:
# the generator holds no default of its own.
HARDWARE_PER_JOINT = ("gear_ratio", "link_encoder_counts_per_rev", "link_encoder_noise_counts")
HARDWARE_ORDER = ("gear_ratio", "link_encoder_counts_per_rev", "link_encoder_noise_counts",
                  "link_velocity", "motor_velocity", "estimator_bandwidth_rad_s",
                  "bus_bitrate_bps", "bus_latency_us", "bus_latency_jitter_us",
                  "bus_drop_probability", "seed", "watchdog_timeout_us", "drive_protocol",
                  "cia402_rated_torque_mNm", "cia402_counts_per_rev", "cia402_boot", "loop_torque_limit_Nm",
                  "loop_torque_slew_Nm_per_s", "stale_after_s", "heartbeat_timeout_s",
                  "max_deflection_rad", "max_start_offset_rad", "start_blend_s")
VELOCITY_SOURCES = {"reported": "fj::VelocitySource::kReported",
                    "estimated": "fj::VelocitySource::kEstimated"}
DRIVE_PROTOCOLS = {"odrive": "fj::sim::DriveProtocol::kCanSimple",
                   "cia402": "fj::sim::DriveProtocol::kCia402"}


def hardware(section, where):
    fields = []
    for key in HARDWARE_ORDER:
        if key not in section:
            continue
        value = section.pop(key)
        if key in HARDWARE_PER_JOINT or key in ("loop_torque_limit_Nm", "max_deflection_rad",
                                                "max_start_offset_rad"):
            fields.append(f".{key} = {{{{{', '.join(repr(v) for v in vec(value, 2, where + '.' + key))}}}}}")
        elif key in ("link_velocity", "motor_velocity"):
            if value not in VELOCITY_SOURCES:
                fail(f"{where}.{key}: must be 'reported' or 'estimated'")
            fields.append(f".{key} = {VELOCITY_SOURCES[value]}")
        elif key == "cia402_boot":  # HardwareParams::cia402_sdo_boot (the image boots by SDO)
            if value not in ("none", "sdo"):
                fail(f"{where}.{key}: must be 'none' or 'sdo'")
            fields.append(f".cia402_sdo_boot = {'true' if value == 'sdo' else 'false'}")
        elif key == "drive_protocol":
            if value not in DRIVE_PROTOCOLS:
                fail(f"{where}.{key}: must be 'odrive' or 'cia402'")
            fields.append(f".{key} = {DRIVE_PROTOCOLS[value]}")
        else:
            fields.append(f".{key} = {float(value)!r}")
    done(section, where)
    return "{" + ", ".join(fields) + "}"


def fail(msg):
    sys.exit("gen_scenario_header: " + msg)


def take(mapping, key, where, default=None, required=True):
    if key in mapping:
        return mapping.pop(key)
    if required and default is None:
        fail(f"{where}: missing '{key}'")
    return default


def done(mapping, where):
    if mapping:
        fail(f"{where}: keys not supported by the PIL image: {sorted(mapping)}")


def vec(value, n, where):
    if not isinstance(value, list) or len(value) != n:
        fail(f"{where}: expected a list of {n}, got {value!r}")
    return [float(v) for v in value]


def diag(value, n, where):
    """A gain: scalar (times identity), diagonal list, or a diagonal matrix."""
    if isinstance(value, (int, float)):
        return [float(value)] * n
    if isinstance(value, list) and len(value) == n and all(isinstance(v, (int, float)) for v in value):
        return [float(v) for v in value]
    if isinstance(value, list) and len(value) == n and all(isinstance(r, list) for r in value):
        for i, row in enumerate(value):
            for j, v in enumerate(row):
                if i != j and float(v) != 0.0:
                    fail(f"{where}: only diagonal gain matrices are supported")
        return [float(value[i][i]) for i in range(n)]
    fail(f"{where}: expected a number, a list of {n} or a diagonal matrix")


def cxx(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "{" + ", ".join(cxx(x) for x in v) + "}"
    if isinstance(v, str):
        return v
    return repr(float(v))


def convert(ident, path):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    out = {}
    name = doc.get("name", ident)
    for k in IGNORED_TOP:
        doc.pop(k, None)
    control = take(doc, "control", path)
    out["period_s"] = float(take(control, "period_s", "control"))
    out["plant_substeps"] = str(int(take(control, "plant_substeps", "control")))
    doc.pop("divergence_threshold_rad", None)  # host-side run guard; the image has its own
    done(control, "control")

    model = take(doc, "model", path)
    if take(model, "type", "model") != "two_link_planar_arm":
        fail(f"{path}: model.type: only two_link_planar_arm is supported")
    links = take(model, "links", "model")
    if len(links) != 2:
        fail(f"{path}: model.links: expected 2")
    out["link_mass_kg"] = [float(l.pop("mass_kg")) for l in links]
    out["link_length_m"] = [float(l.pop("length_m")) for l in links]
    for l in links:
        done(l, "model.links[]")
    out["gravity_m_s2"] = float(take(model, "gravity_m_s2", "model", 9.81))
    out["motor_inertia_kgm2"] = vec(take(model, "motor_inertia_kgm2", "model"), 2, "model")
    out["stiffness_Nm_per_rad"] = vec(take(model, "stiffness_Nm_per_rad", "model"), 2, "model")
    done(model, "model")

    plant = take(doc, "plant", path, default={}, required=False) or {}
    for key in ("torque_limit_Nm", "link_viscous_Nms_per_rad", "motor_viscous_Nms_per_rad"):
        if plant.pop(key, None) is not None:
            fail(f"{path}: plant.{key}: not supported by the PIL image (null only)")
    done(plant, "plant")

    traj = take(doc, "trajectory", path)
    if take(traj, "type", "trajectory") != "sinusoid":
        fail(f"{path}: trajectory.type: only sinusoid is supported")
    for key in ("offset_rad", "amplitude_rad", "frequency_rad_s"):
        out[key] = vec(take(traj, key, "trajectory"), 2, "trajectory." + key)
    out["phase_rad"] = vec(take(traj, "phase_rad", "trajectory", [0.0, 0.0]), 2, "trajectory")
    done(traj, "trajectory")

    c = take(doc, "controller", path)
    kind = take(c, "type", "controller")
    if kind not in ("nonadaptive", "adaptive"):
        fail(f"{path}: controller.type: {kind}")
    out["controller"] = "ControllerKind::kAdaptive" if kind == "adaptive" else "ControllerKind::kNonadaptive"
    for key in ("Lambda_l", "Lambda_m", "K_l", "K_m"):
        out[key] = diag(take(c, key, "controller"), 2, "controller." + key)
    out["epsilon"] = float(take(c, "epsilon", "controller", 0.5))
    out["delta"] = float(take(c, "delta", "controller", 1.0))
    out["k0"] = float(take(c, "k0", "controller", 1.0))
    ki = take(c, "k_integration", "controller", "energy")
    if ki not in ("energy", "euler"):
        fail(f"{path}: controller.k_integration: {ki}")
    out["k_integration_energy"] = ki == "energy"
    if kind == "adaptive":
        out["r"] = float(take(c, "r", "controller", 150.0))
        out["Gamma_theta"] = diag(take(c, "Gamma_theta", "controller"), 5, "controller.Gamma_theta")
        out["Gamma_J"] = diag(take(c, "Gamma_J", "controller"), 2, "controller.Gamma_J")
        out["Gamma_K"] = diag(take(c, "Gamma_K", "controller"), 2, "controller.Gamma_K")
        out["theta_hat0"] = vec(take(c, "theta_hat0", "controller"), 5, "controller.theta_hat0")
        out["J_hat0"] = vec(take(c, "J_hat0", "controller"), 2, "controller.J_hat0")
        out["K_hat0"] = vec(take(c, "K_hat0", "controller"), 2, "controller.K_hat0")
    else:
        out["r"] = 0.0
        for key, n in (("Gamma_theta", 5), ("Gamma_J", 2), ("Gamma_K", 2), ("theta_hat0", 5),
                       ("J_hat0", 2), ("K_hat0", 2)):
            out[key] = [0.0] * n
    done(c, "controller")

    init = take(doc, "initial_state", path)
    out["ql0_rad"] = vec(take(init, "ql_rad", "initial_state"), 2, "initial_state.ql_rad")
    out["dql0_rad_s"] = vec(take(init, "dql_rad_s", "initial_state", [0.0, 0.0]), 2, "initial_state")
    qm = take(init, "qm_rad", "initial_state")
    out["qm0_static"] = qm == "static"
    out["qm0_rad"] = [0.0, 0.0] if qm == "static" else vec(qm, 2, "initial_state.qm_rad")
    out["dqm0_rad_s"] = vec(take(init, "dqm_rad_s", "initial_state", [0.0, 0.0]), 2, "initial_state")
    done(init, "initial_state")
    hw = dict(take(doc, "hardware", path, default={}, required=False) or {})
    # cia402_boot_bus: the image cannot read the bus file; it names it, and the image includes
    # fj-canopen-config's header of its boot tables (tests/pil/CMakeLists.txt, pil_main.cpp).
    bus = hw.pop("cia402_boot_bus", None)
    out["cia402_boot_bus"] = '"' + str(bus).replace('\\', '/').split('/')[-1] + '"' if bus else "nullptr"
    out["hardware"] = hardware(hw, "hardware")
    done(doc, path)

    order = ["controller", "period_s", "plant_substeps", "link_mass_kg", "link_length_m",
             "gravity_m_s2", "motor_inertia_kgm2", "stiffness_Nm_per_rad", "offset_rad",
             "amplitude_rad", "frequency_rad_s", "phase_rad", "Lambda_l", "Lambda_m", "K_l", "K_m",
             "epsilon", "delta", "k0", "k_integration_energy", "r", "Gamma_theta", "Gamma_J",
             "Gamma_K", "theta_hat0", "J_hat0", "K_hat0", "ql0_rad", "dql0_rad_s", "qm0_static",
             "qm0_rad", "dqm0_rad_s", "hardware", "cia402_boot_bus"]
    assert set(order) == set(out), set(order) ^ set(out)
    lines = [f"inline constexpr ScenarioConfig {ident} = {{", f'    .name = "{name}",']
    lines += [f"    .{k} = {cxx(out[k])}," for k in order]
    lines.append("};")
    return "\n".join(lines)


def main(argv):
    if len(argv) < 3:
        fail(__doc__)
    out_path = argv[1]
    blocks = []
    sources = []
    for arg in argv[2:]:
        ident, _, path = arg.partition("=")
        blocks.append(convert(ident, path))
        sources.append(path)
    text = ("#pragma once\n// GENERATED by tests/pil/gen_scenario_header.py from:\n"
            + "".join(f"//   {s}\n" for s in sources)
            + "// Do not edit; edit the YAML.\n#include \"scenario_config.hpp\"\n\nnamespace fj::pil {\n\n"
            + "\n\n".join(blocks) + "\n\n}  // namespace fj::pil\n")
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main(sys.argv)
