#!/usr/bin/env python3
"""check_layers.py finds each kind of breach in a small tree and passes a tree that keeps the rules."""
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
CASES = {
    # file -> include line; expected: does the checker object?
    "hal/src/can/a.cpp": ('#include "teleop/control/error.hpp"', True),
    "hal/src/sim/b.cpp": ('#include "teleop/control/servo_plant.hpp"', False),
    "hal/src/can/c.cpp": ('#include "teleop/hal/canopen/sdo.hpp"', True),
    "hal/src/canopen/d.cpp": ('#include "teleop/hal/can/can_frame.hpp"', False),
    "control/src/e.cpp": ('#include "teleop/hal/core/clock.hpp"', True),
    "control/core/src/f.cpp": ('#include "teleop/control/types.hpp"', True),
    "daemon/src/lib/config/g.cpp": ('#include "teleop/daemon/app/teleop_app.hpp"', True),
    "daemon/src/lib/services/h.cpp": ('#include "teleop/daemon/exchange/event_record.hpp"', False),
    "daemon/src/lib/loop/i.cpp": ('#include "teleop/daemon/exchange/status_snapshot.hpp"', True),
    "daemon/include/teleop/daemon/flat.hpp": ("// a header outside the layer folders", True),
    "daemon/src/main.cpp": ('#include "teleop/daemon/app/teleop_app.hpp"', False),
}


def run(tree):
    return subprocess.run([sys.executable, str(HERE / "check_layers.py"), str(tree)],
                          capture_output=True, text=True, check=False)


def main():
    failures = 0
    for rel, (line, breach) in CASES.items():
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / rel
            path.parent.mkdir(parents=True)
            path.write_text(line + "\n")
            result = run(d)
            flagged = result.returncode == 1 and rel in result.stdout
            if flagged != breach or result.returncode not in (0, 1):
                failures += 1
                print(f"FAIL {rel}: {line!r}: expected {'a breach' if breach else 'no breach'}, "
                      f"got rc {result.returncode}: {result.stdout.strip()} {result.stderr.strip()}")
    print(f"check_layers_test: {len(CASES) - failures} of {len(CASES)} cases as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
