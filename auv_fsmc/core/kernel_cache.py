"""Compile the numba kernels into their on-disk cache (`make` runs this after installing the
`fast` extra), so that the first mission does not pay the cold compile:

    python -m auv_fsmc.core.kernel_cache

Prints how long it took: a cold compile takes several seconds, a start from the cache about
half a second. Without numba it says so and does nothing."""
import sys
import time


def main(argv=None):
    from . import kernels
    if not kernels.numba_available():
        print("numba is not installed (the `fast` extra): the kernels run in CPython")
        return 0
    t0 = time.perf_counter()
    from . import fastloop
    from .kernels import bound_numba
    from .scenario import Scenario
    for model in ("paper", "fossen6dof"):          # the loop on each model it flies
        fastloop.run(*Scenario.from_params_file(None, {"plant_sim": {"model": model}}).build(), 20, binding="numba")
    from .paths import config_dir
    from .simulator import simulate
    simulate(Scenario.from_params_file(config_dir() / "remus_survey.yaml"), t_max=1.0)   # behind the allocator
    from .guidance_check import reference_misses
    reference_misses([Scenario.from_params_file()], t_max=1.0)        # the ideal vehicle's loop
    from .control import SlidingModeController
    SlidingModeController(Scenario.from_params_file().build()[2].cfg, binding="numba")   # the controller node's
    hits = sum(bound_numba.mission_loop.stats.cache_hits.values())
    print(f"numba kernels {'loaded from the cache' if hits else 'compiled and cached'} in "
          f"{time.perf_counter() - t0:.1f} s ({bound_numba.mission_loop.stats.cache_path})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
