// navfuse.read, Drive (its samples as numpy arrays, rejects, notes, info, pickling) and Columns.
#include <cstring>
#include <filesystem>

#include "drivers/field_picker.h"
#include "drivers/info.h"
#include "drivers/recording.h"
#include "drivers/recording_groups.h"
#include "python/py_common.h"

namespace navfuse::python {
namespace {

template <class Sample, class F>
py::array_t<double> Stack3(const std::vector<Sample>& v, F get) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector3d x = get(v[i]);
    for (int k = 0; k < 3; ++k) m(i, k) = x[k];
  }
  return a;
}

template <class Sample, class T, class F>
py::array_t<T> Series(const std::vector<Sample>& v, F get) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto m = a.template mutable_unchecked<1>();
  for (size_t i = 0; i < v.size(); ++i) m(i) = get(v[i]);
  return a;
}

Columns ImuColumns(const Drive& d) {
  Columns c;
  c.rows = d.imu.size();
  const auto& v = d.imu;
  c.arrays["t"] = Series<ImuSample, double>(v, [](const ImuSample& s) { return s.t_s; });
  c.arrays["gyro"] = Stack3(v, [](const ImuSample& s) { return s.gyro_rad_s; });
  c.arrays["accel"] = Stack3(v, [](const ImuSample& s) { return s.accel_m_s2; });
  c.arrays["mag"] = Stack3(v, [](const ImuSample& s) { return s.mag_gauss; });
  c.arrays["ypr_deg"] = Stack3(v, [](const ImuSample& s) {
    return Eigen::Vector3d(s.yaw_rad, s.pitch_rad, s.roll_rad) * (180.0 / M_PI);
  });
  return c;
}

Columns GpsColumns(const Drive& d) {
  Columns c;
  c.rows = d.gps.size();
  const auto& v = d.gps;
  using G = GpsFix;
  c.arrays["t"] = Series<G, double>(v, [](const G& f) { return f.t_s; });
  c.arrays["utc_s"] = Series<G, double>(v, [](const G& f) { return f.utc_s; });
  c.arrays["time_of_day_s"] = Series<G, double>(v, [](const G& f) { return f.time_of_day_s; });
  c.arrays["lat_deg"] = Series<G, double>(v, [](const G& f) { return f.lat_deg; });
  c.arrays["lon_deg"] = Series<G, double>(v, [](const G& f) { return f.lon_deg; });
  c.arrays["alt_m"] = Series<G, double>(v, [](const G& f) { return f.alt_m; });
  c.arrays["fix_quality"] = Series<G, int>(v, [](const G& f) { return f.fix_quality; });
  c.arrays["satellites"] = Series<G, int>(v, [](const G& f) { return f.satellites; });
  c.arrays["hdop"] = Series<G, double>(v, [](const G& f) { return f.hdop; });
  c.arrays["speed_m_s"] = Series<G, double>(v, [](const G& f) { return f.speed_m_s; });
  c.arrays["course_deg"] = Series<G, double>(v, [](const G& f) { return f.course_deg; });
  return c;
}

py::list Rejects(const Drive& d) {
  py::list l;
  for (const RejectedLine& r : d.rejects) {
    py::dict x;
    x["source"] = r.source;
    x["line"] = r.line;
    x["reason"] = r.reason;
    x["text"] = r.text;
    l.append(x);
  }
  return l;
}

// Drive pickled: the samples' bytes (plain doubles and ints) and the rest as JSON.
template <class T>
py::bytes Bytes(const std::vector<T>& v) {
  return py::bytes(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
std::vector<T> FromBytes(const py::bytes& b) {
  const std::string s = b;
  if (s.size() % sizeof(T)) throw std::runtime_error("navfuse.Drive: corrupt pickle");
  std::vector<T> v(s.size() / sizeof(T));
  if (!v.empty()) std::memcpy(static_cast<void*>(v.data()), s.data(), s.size());
  return v;
}

nlohmann::json DriveRestJson(const Drive& d) {
  nlohmann::json lines = nlohmann::json::array(), rejects = nlohmann::json::array();
  for (const LogLine& l : d.lines) lines.push_back({l.t_ns, static_cast<int>(l.stream), l.text});
  for (const RejectedLine& r : d.rejects)
    rejects.push_back({r.source, r.line, r.reason, r.text, r.in_log});
  return {
      {"lines", lines},
      {"rejects", rejects},
      {"sources", d.sources},
      {"origin", d.origin},
      {"comments", d.comments},
      {"notes", d.notes},
      {"mag_units_found", d.mag_units_found},
      {"reencoded", d.reencoded},
      {"counts", {d.no_fix_count, d.ignored_sentences, d.duplicates_dropped, d.time_backwards}}};
}

py::tuple DriveState(const PyDrive& p) {
  const Drive& d = *p.drive;
  // Invalid UTF-8 (a rejected line of a binary file) becomes U+FFFD.
  nlohmann::json j = DriveRestJson(d);
  if (p.grouping) j["grouping"] = *p.grouping;
  const std::string rest = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return py::make_tuple(1, Bytes(d.imu), Bytes(d.gps), py::bytes(rest));
}

PyDrive DriveFromState(const py::tuple& t) {
  if (t.size() != 4 || t[0].cast<int>() != 1)
    throw std::runtime_error("navfuse.Drive: not a pickle of this version of navfuse");
  auto d = std::make_shared<Drive>();
  d->imu = FromBytes<ImuSample>(t[1].cast<py::bytes>());
  d->gps = FromBytes<GpsFix>(t[2].cast<py::bytes>());
  const nlohmann::json j = nlohmann::json::parse(std::string(t[3].cast<py::bytes>()));
  for (const auto& l : j["lines"])
    d->lines.push_back({l[0].get<int64_t>(), static_cast<Stream>(l[1].get<int>()), l[2]});
  for (const auto& r : j["rejects"])
    d->rejects.push_back({r[0], r[1].get<int64_t>(), r[2], r[3], r[4].get<bool>()});
  d->sources = j["sources"].get<std::vector<std::string>>();
  d->origin = j["origin"].get<std::vector<std::string>>();
  d->comments = j["comments"].get<std::vector<std::pair<size_t, std::string>>>();
  d->notes = j["notes"].get<std::vector<std::string>>();
  d->mag_units_found = j["mag_units_found"];
  d->reencoded = j["reencoded"];
  const auto& c = j["counts"];
  d->no_fix_count = c[0];
  d->ignored_sentences = c[1];
  d->duplicates_dropped = c[2];
  d->time_backwards = c[3];
  if (!j.contains("grouping")) return PyDrive{d, nullptr};
  return PyDrive{d, std::make_shared<const nlohmann::json>(j["grouping"])};
}

PyDrive Read(const py::args& paths, const py::object& columns, double text_imu_rate_hz,
             const std::string& date, const py::object& msg_path) {
  std::vector<std::string> p;
  for (const auto& a : paths) p.push_back(py::str(py::module_::import("os").attr("fspath")(a)));
  if (p.empty()) throw py::type_error("navfuse.read: give at least one recording");
  ReadOptions options;
  options.text_imu_rate_hz = text_imu_rate_hz;
  options.date = date;
  if (py::isinstance<py::str>(msg_path) || py::hasattr(msg_path, "__fspath__")) {
    options.msg_paths.push_back(py::str(py::module_::import("os").attr("fspath")(msg_path)));
  } else if (!msg_path.is_none()) {
    for (const auto& m : msg_path)
      options.msg_paths.push_back(py::str(py::module_::import("os").attr("fspath")(m)));
  }
  if (!columns.is_none()) {
    std::string spec;
    if (py::isinstance<py::dict>(columns)) {
      for (const auto& [k, v] : columns.cast<py::dict>())
        spec += (spec.empty() ? "" : ",") + py::str(k).cast<std::string>() + "=" +
                py::str(v).cast<std::string>();
    } else {
      spec = columns.cast<std::string>();
    }
    const std::string err = ParseColumnMap(spec, &options.columns);
    if (!err.empty()) throw py::value_error("--columns: " + err);
  }
  // As the command reads its inputs (apps/common.cc ReadInputs): grouped into recordings, one
  // of them.
  auto d = std::make_shared<Drive>();
  RecordingGroups groups;
  Status st;
  {
    py::gil_scoped_release release;
    st = GroupRecordings(p, options, GroupingOptions(), &groups);
    std::vector<std::string> argv = {"navfuse.read"};
    argv.insert(argv.end(), p.begin(), p.end());
    if (st.ok()) st = RequireOneRecording(groups, p, argv);
    if (st.ok()) st = ReadGroupedRecording(&groups, 0, options, d.get());
  }
  if (!st.ok()) {
    bool missing = false;
    for (const auto& x : p) missing = missing || !std::filesystem::exists(x);
    const std::string& m = st.message();
    Raise(st, missing || m.find(": cannot open") != std::string::npos ||
                  m.find(": cannot read") != std::string::npos);
  }
  const nlohmann::json grouping = {{"recordings", RecordingsJson(groups)},
                                   {"input_notes", groups.notes}};
  return PyDrive{d, std::make_shared<const nlohmann::json>(grouping)};
}

}  // namespace

py::array_t<double> Column(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
  return a;
}

std::shared_ptr<const Drive> DriveArgument(py::handle o) {
  if (py::isinstance<PyDrive>(o)) return o.cast<PyDrive>().drive;
  py::module_ m = py::module_::import("navfuse");
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o))
    return m.attr("read")(*o).cast<PyDrive>().drive;
  return m.attr("read")(o).cast<PyDrive>().drive;
}

std::vector<std::string> DriveInputs(const Drive& d) { return d.sources; }

[[noreturn]] void Raise(const Status& st, bool os_error) {
  if (os_error) {
    PyErr_SetString(PyExc_OSError, st.message().c_str());
    throw py::error_already_set();
  }
  throw py::value_error(st.message());
}

void BindDrive(py::module_& m) {
  py::class_<Columns>(m, "Columns",
                      "A table of numpy arrays by column name, one row per sample or epoch: "
                      "c.name or c['name'], c.keys(), len(c) rows.")
      .def("__getattr__",
           [](const Columns& c, const std::string& k) -> py::object {
             if (!c.arrays.contains(k)) throw py::attribute_error("no column '" + k + "'");
             return c.arrays[py::str(k)];
           })
      .def("__getitem__",
           [](const Columns& c, const std::string& k) -> py::object {
             if (!c.arrays.contains(k)) throw py::key_error(k);
             return c.arrays[py::str(k)];
           })
      .def("__contains__",
           [](const Columns& c, const std::string& k) { return c.arrays.contains(k); })
      .def(
          "keys", [](const Columns& c) { return c.arrays.attr("keys")(); },
          "The column names, in order.")
      .def(
          "items", [](const Columns& c) { return c.arrays.attr("items")(); },
          "(name, array) pairs, in order.")
      .def(
          "as_dict", [](const Columns& c) { return py::dict(c.arrays); },
          "A dict of the arrays (name -> numpy array).")
      .def("__len__", [](const Columns& c) { return c.rows; })
      .def("__dir__", [](const Columns& c) { return py::list(c.arrays.attr("keys")()); })
      .def("__repr__",
           [](const Columns& c) {
             return "<navfuse.Columns " + std::to_string(c.rows) + " rows: " +
                    py::str(", ").attr("join")(c.arrays.attr("keys")()).cast<std::string>() + ">";
           })
      .def(py::pickle([](const Columns& c) { return py::make_tuple(c.arrays, c.rows); },
                      [](const py::tuple& t) {
                        return Columns{t[0].cast<py::dict>(), t[1].cast<size_t>()};
                      }));

  py::class_<PyDrive>(m, "Drive",
                      "One recording in memory, as the command reads it (navfuse.read). imu and "
                      "gps are Columns of numpy arrays; rejects, notes and sources what `navfuse "
                      "info` reports; info() the `info --json` report. Picklable.")
      .def_property_readonly(
          "imu", [](const PyDrive& p) { return ImuColumns(*p.drive); },
          "IMU samples: t (Unix s, receive time), gyro (N x 3 rad/s), accel (N x 3 m/s^2), mag "
          "(N x 3 gauss), ypr_deg (N x 3: the VN-100's yaw, pitch, roll in degrees; NaN where "
          "absent). Body frame x forward, y right, z down.")
      .def_property_readonly(
          "gps", [](const PyDrive& p) { return GpsColumns(*p.drive); },
          "GPS fixes: t (Unix s, receive time), utc_s, time_of_day_s, lat_deg, lon_deg, alt_m, "
          "fix_quality, satellites (-1: unknown), hdop, speed_m_s, course_deg (NaN where the "
          "recording has none).")
      .def_property_readonly(
          "rejects", [](const PyDrive& p) { return Rejects(*p.drive); },
          "The rejected lines: a list of dicts with source, line, reason and text.")
      .def_property_readonly(
          "notes", [](const PyDrive& p) { return p.drive->notes; },
          "What the readers found worth saying (units, re-encoding).")
      .def_property_readonly(
          "sources", [](const PyDrive& p) { return p.drive->sources; }, "The files read.")
      .def(
          "info",
          [](const PyDrive& p, double gap_s) {
            InfoOptions o;
            o.gap_threshold_s = gap_s;
            nlohmann::json j = DriveInfoJson(*p.drive, o);
            if (p.grouping) j.update(*p.grouping);
            return JsonToPython(j);
          },
          py::arg("gap_s") = 0.5,
          "What `navfuse info --json` prints, as a dict: counts, rates, duration, time span, "
          "gaps longer than gap_s (s), rejects by reason, units found; the recordings the "
          "inputs held and the notes on what was set apart (recordings, input_notes).")
      .def("__repr__",
           [](const PyDrive& p) {
             return "<navfuse.Drive " + std::to_string(p.drive->imu.size()) + " IMU samples, " +
                    std::to_string(p.drive->gps.size()) + " GPS fixes>";
           })
      .def(py::pickle(&DriveState, &DriveFromState));

  m.def("read", &Read, py::arg("columns") = py::none(), py::arg("text_imu_rate_hz") = 40.0,
        py::arg("date") = "", py::arg("msg_path") = py::none(),
        "read(*paths, columns=None, text_imu_rate_hz=40.0, date='', msg_path=None) -> Drive\n\n"
        "Reads recordings into one Drive, as the command does: navfuse drive logs, NMEA/VN-100 "
        "text, CSV, ROS 1 bags, ROS 2 bags (.db3, MCAP), MATLAB .mat, or folders of them.\n"
        "columns: CSV column roles by hand ('t=time,gyro_x=wx,...' or a dict), as --columns.\n"
        "text_imu_rate_hz: VN-100 text without timestamps, the rate to assume (Hz).\n"
        "date: NMEA text with no date and no timestamps, the UTC date YYYY-MM-DD.\n"
        "msg_path: a folder of .msg files, or a list of them, for bag message types the bag "
        "does not describe, as --msg-path.\n"
        "Raises OSError when a file cannot be opened, ValueError when it is not a recording "
        "navfuse can use, with the command's message.");
}

}  // namespace navfuse::python
