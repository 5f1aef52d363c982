"""The simulated rover driver `sim`: a truth terrain the planner never sees, driven on the
plan's schedule and photographed by ray casting (DESIGN §8)."""

from __future__ import annotations

from pvt_app.hookspecs import CommandRegister, Register, hookimpl
from pvt_app.rover.contract import RoverDriverPlugin


@hookimpl
def pvt_register_rover_drivers(register: Register[RoverDriverPlugin]) -> None:
    from pvt_rover_sim.driver import SimRover

    register(SimRover())


@hookimpl
def pvt_register_commands(commands: CommandRegister) -> None:
    from pvt_rover_sim.bench import add_bench_render_arguments, cmd_bench_render

    sp = commands.add("render", cmd_bench_render, "simulated-rover rendering time, serial vs two workers",
                      group="bench")
    add_bench_render_arguments(sp)

    from pvt_rover_sim.lab_cli import add_lab_arguments, cmd_lab

    lab = commands.add("lab", cmd_lab, "in-silico Appendix A lab: render, count SIFT features, fit eq. 4.3",
                       group="thresholds",
                       description="Render a patch of truth terrain over view and sun angles, count and match "
                       "SIFT features, fit eq. 4.3's k values and the §4.4.2 detectability surface.")
    add_lab_arguments(lab)
