"""What the binding costs: `Problem.cost` on a (100, dim) batch against the same evaluations
inside Rust (the divan benchmark `evaluate_detour`), and how long `import agripath` takes.

    python bench/python_binding.py   (with the package installed: pip install ./python)

Prints the medians of repeated runs; docs/python.md has the measured numbers.
"""

import statistics
import subprocess
import sys
import time

import numpy as np

import agripath

DETOUR = [9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3]


def main():
    problem = agripath.Problem("paper")
    X = np.tile(DETOUR, (100, 1))
    for threads in (1, 2):
        problem.cost(X, threads=threads)  # warm the thread pool and caches
        times = []
        for _ in range(200):
            t0 = time.perf_counter()
            problem.cost(X, threads=threads)
            times.append(time.perf_counter() - t0)
        per = statistics.median(times) / 100 * 1e6
        print(f"Problem.cost, (100, {problem.dim}) batch of the benchmark detour, {threads} thread(s): "
              f"{per:.2f} us an evaluation (median of 200 batches; fastest {min(times) / 100 * 1e6:.2f})")
    imports = []
    for _ in range(10):
        out = subprocess.run(
            [sys.executable, "-c",
             "import time; t = time.perf_counter(); import agripath; print(time.perf_counter() - t)"],
            check=True, capture_output=True, text=True)
        imports.append(float(out.stdout))
    print(f"import agripath: median {statistics.median(imports) * 1e3:.1f} ms over 10 fresh interpreters "
          f"(fastest {min(imports) * 1e3:.1f})")


if __name__ == "__main__":
    main()
