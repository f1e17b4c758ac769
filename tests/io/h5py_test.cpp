// The file is readable by the tool users reach for: h5py (if /usr/bin/python3 has it) sees the
// documented names, shapes, dtypes and values. Skipped where h5py is not installed.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io_support.hpp"

namespace oedo::test {
namespace {

using H5py = IoTest;

constexpr const char* kScript = R"PY(
import sys
import h5py
import numpy as np

path, x21, P1 = sys.argv[1], float.fromhex(sys.argv[2]), float.fromhex(sys.argv[3])
with h5py.File(path, "r") as f:
    assert f.attrs["schema_version"] == 1, f.attrs["schema_version"]
    assert isinstance(f.attrs["scene"], str) and "N = 5" in f.attrs["scene"]
    assert f.attrs["seed"] == 7
    assert f.attrs["created_by"].startswith("oedo ")
    assert "2a = 1" in f.attrs["units"]
    assert f["pins"].shape == (5, 7, 3) and f["pins"].dtype == np.float64
    assert f["snapshots"].attrs["count"] == 2
    assert sorted(f["snapshots"], key=int) == ["0", "1"]
    s = f["snapshots/0"]
    pos = s["position"][...]
    assert pos.shape == (5, 3) and pos.dtype == np.float64
    assert pos[2, 1] == x21, (pos[2, 1], x21)
    assert s["orientation"].shape == (5, 4)
    assert np.allclose(np.linalg.norm(s["orientation"][...], axis=1), 1.0)
    assert s["bonds"].shape == (5, 4) and s["bonds"].dtype == np.int32
    assert s["aggregate"].shape == (5,) and s["aggregate"].dtype == np.int32
    assert "slab" not in s
    assert s.attrs["box"].shape == (3,) and s.attrs["has_walls"] == 1
    assert s.attrs["pressure"] == 0.5
    t = f["snapshots/1"]
    assert t["bonds"].shape == (0, 4)
    assert t["slab"].shape == (5,) and t["slab"].dtype == np.int8
    steps = {name: f["steps"][name][...] for name in f["steps"]}
    assert sorted(steps) == ["P", "phi"], sorted(steps)
    assert steps["P"].shape == (3,) and steps["P"][1] == P1
print("ok")
)PY";

std::string hex(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", x);
  return buffer;
}

TEST_F(H5py, FileOpensWithH5py) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no h5py";
  const auto path = file("run.h5");
  const State first = random_state(5, 7, 21);
  State second = first;
  second.bonds = BondList(5, 7);
  second.slab = {1, 1, 0, -1, -1};
  OutputFile out = OutputFile::create(path, test_header(), first);
  out.write_snapshot(0, first, {{"pressure", 0.5}});
  out.write_snapshot(1, second, {{"pressure", 1.0}});
  const double P1 = 0.01 * 1.2589254117941673;
  for (double P : {0.01, P1, P1 * 1.2589254117941673}) out.append_step({{"P", P}, {"phi", 0.1}});
  out.commit();

  const auto script = file("check.py");
  { std::ofstream(script) << kScript; }
  const auto log = file("log.txt");
  const std::string command = "/usr/bin/python3 '" + script.string() + "' '" + path.string() +
                              "' " + hex(first.position[2].y()) + " " + hex(P1) + " > '" +
                              log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream output;
  output << std::ifstream(log).rdbuf();
  EXPECT_EQ(status, 0) << output.str();
  EXPECT_EQ(output.str(), "ok\n");
}

}  // namespace
}  // namespace oedo::test
