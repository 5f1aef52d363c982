"""The simulated rover driver `sim`: a truth terrain the planner never sees, driven on the
plan's schedule and photographed by ray casting (DESIGN §8)."""

from __future__ import annotations

from pvt_app.commands.register import CommandRegister
from pvt_app.hookspecs import Register, hookimpl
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
