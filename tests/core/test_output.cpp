// VTK series read back with VTK's own XML readers; HDF5 checkpoints round-trip bit for bit;
// CSV and JSON refuse non-finite values.
#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/json_output.hpp"
#include "core/table.hpp"
#include "core/vtk_output.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

using namespace softsand;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("softsand_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("vtk: particles written as .vtp are read back by VTK's reader") {
  const fs::path dir = fresh_dir("vtp");
  PolyData p;
  p.points = {0, 0, 0, 1e-3, 2e-3, 3e-3, -1, 0.5, 0.25};
  p.point_data.push_back({"radius", 1, {1e-4, 2e-4, 3e-4}});
  p.point_data.push_back({"velocity", 3, {1, 2, 3, 4, 5, 6, 7, 8, 9}});
  p.point_ints.push_back({"id", {7, 8, 9}});
  PvdSeries series(dir / "particles.pvd");
  write_vtp(dir / "particles_0.vtp", p);
  series.add(0.0, "particles_0.vtp");
  write_vtp(dir / "particles_1.vtp", p);
  series.add(2.5e-3, "particles_1.vtp");

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((dir / "particles_1.vtp").c_str());
  reader->Update();
  vtkPolyData* out = reader->GetOutput();
  REQUIRE(out->GetNumberOfPoints() == 3);
  double x[3];
  out->GetPoint(1, x);
  CHECK(x[0] == 1e-3);
  CHECK(x[2] == 3e-3);
  vtkDataArray* v = out->GetPointData()->GetArray("velocity");
  REQUIRE(v != nullptr);
  CHECK(v->GetNumberOfComponents() == 3);
  CHECK(v->GetComponent(2, 1) == 8);
  CHECK(out->GetPointData()->GetArray("id")->GetComponent(0, 0) == 7);
  const std::string pvd = slurp(dir / "particles.pvd");
  CHECK(pvd.find("timestep=\"0.0025\"") != std::string::npos);
  CHECK(pvd.find("particles_1.vtp") != std::string::npos);
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename().string()[0] != '.');
}

TEST_CASE("vtk: lattice fields written as .vti are read back") {
  const fs::path dir = fresh_dir("vti");
  ImageData img;
  img.cells = {4, 3, 2};
  img.origin = {0, 0, 0};
  img.spacing = {0.5, 0.5, 0.5};
  DataArray pr{"pressure", 1, {}};
  for (int i = 0; i < 24; ++i) pr.values.push_back(i * 1.5);
  img.cell_data.push_back(pr);
  write_vti(dir / "fluid_0.vti", img);
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((dir / "fluid_0.vti").c_str());
  reader->Update();
  vtkImageData* out = reader->GetOutput();
  CHECK(out->GetNumberOfCells() == 24);
  CHECK(out->GetCellData()->GetArray("pressure")->GetComponent(23, 0) == 23 * 1.5);
}

TEST_CASE("vtk: a NaN never reaches a file") {
  const fs::path dir = fresh_dir("vtpnan");
  PolyData p;
  p.points = {0, 0, 0};
  p.point_data.push_back({"radius", 1, {std::numeric_limits<double>::quiet_NaN()}});
  CHECK_THROWS_AS(write_vtp(dir / "bad.vtp", p), InstabilityError);
  CHECK_FALSE(fs::exists(dir / "bad.vtp"));
}

TEST_CASE("checkpoint: HDF5 round-trip is bit for bit") {
  const fs::path dir = fresh_dir("h5");
  Checkpoint c;
  std::vector<double> x = {0.1, 1.0 / 3.0, -0.0, std::numeric_limits<double>::denorm_min(), 1e300};
  c.put("particles/x", x);
  c.put("ids", std::vector<std::int64_t>{1, -2, 1LL << 60});
  c.put_text("case", "material:\n  density: 2650\n");
  c.put_scalar("time", 0.125);
  c.save(dir / "state.h5");
  Checkpoint d = Checkpoint::load(dir / "state.h5");
  CHECK(d == c);
  const auto& y = d.reals("particles/x");
  REQUIRE(y.size() == x.size());
  CHECK(std::memcmp(y.data(), x.data(), x.size() * sizeof(double)) == 0);
  CHECK(std::signbit(y[2]));
  CHECK_THROWS_AS(d.reals("nope"), IoError);
  std::ofstream(dir / "junk.h5") << "not hdf5";
  CHECK_THROWS_AS(Checkpoint::load(dir / "junk.h5"), InputError);
  // Cut short at any length, or one byte changed anywhere: refused as truncated or corrupt.
  std::ifstream in(dir / "state.h5", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (std::size_t len : {bytes.size() - 1, bytes.size() - 17, bytes.size() / 2, std::size_t(100)}) {
    std::ofstream(dir / "cut.h5", std::ios::binary) << bytes.substr(0, len);
    CHECK_THROWS_WITH_AS(Checkpoint::load(dir / "cut.h5"), doctest::Contains("truncated or corrupt"), InputError);
  }
  for (std::size_t off = 8; off < bytes.size(); off += 97) {
    std::string b = bytes;
    b[off] = static_cast<char>(b[off] ^ 0x10);
    std::ofstream(dir / "flip.h5", std::ios::binary) << b;
    CHECK_THROWS_AS(Checkpoint::load(dir / "flip.h5"), InputError);
  }
}

TEST_CASE("csv and json: non-finite values are refused") {
  const fs::path dir = fresh_dir("csv");
  CsvSeries s(dir / "t.csv", {"time", "value"});
  s.add({0.0, 1.0});
  CHECK_THROWS_AS(s.add({1.0, std::numeric_limits<double>::infinity()}), InstabilityError);
  s.flush();
  CHECK(slurp(dir / "t.csv") == "time,value\n0,1\n");
  nlohmann::json j;
  j["a"]["b"] = std::nan("");
  CHECK_THROWS_AS(write_json_atomic(dir / "s.json", j), InstabilityError);
  CHECK_FALSE(fs::exists(dir / "s.json"));
}
