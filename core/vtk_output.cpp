#include "core/vtk_output.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace softsand {

void check_finite(const DataArray& a, const std::string& what) {
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (!std::isfinite(a.values[i]))
      throw InstabilityError("non-finite value in " + what + " array '" + a.name + "' at entry " +
                             std::to_string(i / static_cast<std::size_t>(a.components)) +
                             "; nothing was written (the run has blown up)");
}

namespace {

vtkNew<vtkDoubleArray> to_vtk(const DataArray& a, std::size_t count, const std::string& what) {
  if (a.values.size() != count * static_cast<std::size_t>(a.components))
    throw IoError("array '" + a.name + "' of " + what + " has " + std::to_string(a.values.size()) +
                  " values, expected " + std::to_string(count * a.components));
  check_finite(a, what);
  vtkNew<vtkDoubleArray> arr;
  arr->SetName(a.name.c_str());
  arr->SetNumberOfComponents(a.components);
  arr->SetNumberOfTuples(static_cast<vtkIdType>(count));
  std::copy(a.values.begin(), a.values.end(), arr->GetPointer(0));
  return arr;
}

vtkNew<vtkTypeInt64Array> to_vtk(const IntArray& a, std::size_t count, const std::string& what) {
  if (a.values.size() != count)
    throw IoError("array '" + a.name + "' of " + what + " has " + std::to_string(a.values.size()) +
                  " values, expected " + std::to_string(count));
  vtkNew<vtkTypeInt64Array> arr;
  arr->SetName(a.name.c_str());
  arr->SetNumberOfTuples(static_cast<vtkIdType>(count));
  std::copy(a.values.begin(), a.values.end(), arr->GetPointer(0));
  return arr;
}

template <class Writer>
void write_with(Writer& writer, const std::filesystem::path& path) {
  const auto tmp = temporary_name(path);
  writer->SetFileName(tmp.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw binary appended data
  writer->SetCompressorTypeToNone();
  if (writer->Write() != 1) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw IoError("VTK could not write " + path.string());
  }
  commit_file(tmp, path);
}

}  // namespace

void write_vtp(const std::filesystem::path& path, const PolyData& data) {
  const std::size_t n = data.points.size() / 3;
  DataArray pts{"points", 3, data.points};
  check_finite(pts, path.filename().string());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i)
    points->SetPoint(static_cast<vtkIdType>(i), data.points[3 * i], data.points[3 * i + 1], data.points[3 * i + 2]);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  if (data.triangles.empty()) {
    vtkNew<vtkCellArray> verts;
    for (std::size_t i = 0; i < n; ++i) {
      const vtkIdType id = static_cast<vtkIdType>(i);
      verts->InsertNextCell(1, &id);
    }
    poly->SetVerts(verts);
  } else {
    vtkNew<vtkCellArray> tris;
    for (const auto& t : data.triangles) {
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      tris->InsertNextCell(3, ids);
    }
    poly->SetPolys(tris);
  }
  const std::string what = path.filename().string();
  for (const DataArray& a : data.point_data) poly->GetPointData()->AddArray(to_vtk(a, n, what));
  for (const IntArray& a : data.point_ints) poly->GetPointData()->AddArray(to_vtk(a, n, what));
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  write_with(writer, path);
}

void write_vti(const std::filesystem::path& path, const ImageData& data) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(data.cells[0] + 1, data.cells[1] + 1, data.cells[2] + 1);  // points
  image->SetOrigin(data.origin[0], data.origin[1], data.origin[2]);
  image->SetSpacing(data.spacing[0], data.spacing[1], data.spacing[2]);
  const std::size_t ncells = static_cast<std::size_t>(data.cells[0]) * data.cells[1] * data.cells[2];
  const std::string what = path.filename().string();
  for (const DataArray& a : data.cell_data) image->GetCellData()->AddArray(to_vtk(a, ncells, what));
  for (const IntArray& a : data.cell_ints) image->GetCellData()->AddArray(to_vtk(a, ncells, what));
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  write_with(writer, path);
}

PvdSeries::PvdSeries(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) { rewrite(); }

void PvdSeries::add(double time_s, const std::string& file) {
  entries_.emplace_back(time_s, file);
  rewrite();
}

void PvdSeries::rewrite() const {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& [t, f] : entries_) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", t);
    os << "    <DataSet timestep=\"" << buf << "\" part=\"0\" file=\"" << f << "\"/>\n";
  }
  os << "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path_, os.str());
}

}  // namespace softsand
