#include "imgiv/gnss/rinex_observation_writer.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace imgiv::gnss {
namespace {

std::string fmt(const char* format, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

std::string timeLine(const GnssTime& t) {
  const CalendarTime c = t.rounded(1e-7).toCalendar();
  return fmt("%6d%6d%6d%6d%6d%13.7f     GPS", c.year, c.month, c.day, c.hour, c.minute, c.second);
}

}  // namespace

std::string rinexHeaderLine(const std::string& content, const std::string& label) {
  std::string line = content.substr(0, 60);
  line.resize(60, ' ');
  line += label.substr(0, 20);
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line + "\n";
}

RinexObservationWriter::RinexObservationWriter(const std::string& path)
    : file_(std::make_unique<std::ofstream>(path)), os_(file_.get()) {
  if (!*file_) throw std::runtime_error("RINEX observation writer: cannot open '" + path + "'");
}

RinexObservationWriter::RinexObservationWriter(std::ostream& os) : os_(&os) {}

void RinexObservationWriter::writeHeader(const ObservationHeader& h) {
  header_ = h;
  std::ostream& os = *os_;
  os << rinexHeaderLine(fmt("%9.2f%11s%-20s%c", 3.04, "", "OBSERVATION DATA", h.file_system),
                        "RINEX VERSION / TYPE");
  os << rinexHeaderLine(fmt("%-20.20s%-20.20s%-20.20s", h.program.c_str(), h.run_by.c_str(),
                            h.date.c_str()),
                        "PGM / RUN BY / DATE");
  for (const std::string& c : h.comments) os << rinexHeaderLine(c, "COMMENT");
  os << rinexHeaderLine(h.marker_name, "MARKER NAME");
  if (!h.marker_number.empty()) os << rinexHeaderLine(h.marker_number, "MARKER NUMBER");
  if (!h.marker_type.empty()) os << rinexHeaderLine(h.marker_type, "MARKER TYPE");
  os << rinexHeaderLine(fmt("%-20.20s%-40.40s", h.observer.c_str(), h.agency.c_str()),
                        "OBSERVER / AGENCY");
  os << rinexHeaderLine(fmt("%-20.20s%-20.20s%-20.20s", h.receiver_number.c_str(),
                            h.receiver_type.c_str(), h.receiver_version.c_str()),
                        "REC # / TYPE / VERS");
  os << rinexHeaderLine(fmt("%-20.20s%-20.20s", h.antenna_number.c_str(), h.antenna_type.c_str()),
                        "ANT # / TYPE");
  os << rinexHeaderLine(fmt("%14.4f%14.4f%14.4f", h.approx_position_m.x(), h.approx_position_m.y(),
                            h.approx_position_m.z()),
                        "APPROX POSITION XYZ");
  os << rinexHeaderLine(fmt("%14.4f%14.4f%14.4f", h.antenna_delta_hen_m.x(),
                            h.antenna_delta_hen_m.y(), h.antenna_delta_hen_m.z()),
                        "ANTENNA: DELTA H/E/N");
  for (const auto& [system, codes] : h.obs_types) {
    std::string line = fmt("%c  %3d", systemLetter(system), static_cast<int>(codes.size()));
    for (std::size_t i = 0; i < codes.size(); ++i) {
      if (i > 0 && i % 13 == 0) {
        os << rinexHeaderLine(line, "SYS / # / OBS TYPES");
        line = "      ";
      }
      std::string code = codes[i].substr(0, 3);
      code.resize(3, ' ');  // A3: "X1" (channel) keeps its column
      line += ' ';
      line += code;
    }
    os << rinexHeaderLine(line, "SYS / # / OBS TYPES");
  }
  if (!h.signal_strength_unit.empty())
    os << rinexHeaderLine(h.signal_strength_unit, "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0) os << rinexHeaderLine(fmt("%10.3f", h.interval_s), "INTERVAL");
  if (h.time_of_first_obs) os << rinexHeaderLine(timeLine(*h.time_of_first_obs), "TIME OF FIRST OBS");
  if (h.time_of_last_obs) os << rinexHeaderLine(timeLine(*h.time_of_last_obs), "TIME OF LAST OBS");
  for (const auto& [system, codes] : h.obs_types)
    os << rinexHeaderLine(fmt("%c", systemLetter(system)), "SYS / PHASE SHIFT");
  if (h.obs_types.count(GnssSystem::kGlonass) || !h.glonass_slots.empty()) {
    std::string line = fmt("%3d ", static_cast<int>(h.glonass_slots.size()));
    int n = 0;
    for (const auto& [slot, k] : h.glonass_slots) {
      if (n > 0 && n % 8 == 0) {
        os << rinexHeaderLine(line, "GLONASS SLOT / FRQ #");
        line = "    ";
      }
      line += fmt("R%02d %2d ", slot, k);
      ++n;
    }
    os << rinexHeaderLine(line, "GLONASS SLOT / FRQ #");
    os << rinexHeaderLine(" C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000",
                          "GLONASS COD/PHS/BIS");
  }
  if (h.leap_seconds) os << rinexHeaderLine(fmt("%6d", *h.leap_seconds), "LEAP SECONDS");
  os << rinexHeaderLine("", "END OF HEADER");
  header_written_ = true;
}

void RinexObservationWriter::writeEpoch(const ObservationEpoch& epoch) {
  if (!header_written_) throw std::logic_error("RINEX observation writer: writeEpoch before writeHeader");
  std::ostream& os = *os_;
  const CalendarTime c = epoch.time.rounded(1e-7).toCalendar();
  // Only satellites of systems in the header are written.
  std::vector<const SatelliteObservation*> sats;
  for (const auto& s : epoch.satellites)
    if (header_.obs_types.count(s.sat.system)) sats.push_back(&s);
  std::string line = fmt("> %4d %02d %02d %02d %02d%11.7f  %1d%3d", c.year, c.month, c.day, c.hour,
                         c.minute, c.second, epoch.flag, static_cast<int>(sats.size()));
  if (epoch.receiver_clock_offset_s != 0.0)
    line += fmt("      %15.12f", epoch.receiver_clock_offset_s);
  os << line << "\n";
  for (const SatelliteObservation* s : sats) {
    std::string out = s->sat.toString();
    const auto& codes = header_.obs_types.at(s->sat.system);
    for (const std::string& code : codes) {
      const ObservationValue* v = s->find(code);
      if (v == nullptr || !std::isfinite(v->value) || std::fabs(v->value) >= 1e10) {
        out += "                ";
        continue;
      }
      out += fmt("%14.3f", v->value);
      out += v->lli > 0 ? static_cast<char>('0' + v->lli % 10) : ' ';
      out += v->ssi > 0 ? static_cast<char>('0' + v->ssi % 10) : ' ';
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    os << out << "\n";
  }
}

void writeRinexObservationFile(const std::string& path, const ObservationHeader& header,
                               const std::vector<ObservationEpoch>& epochs) {
  RinexObservationWriter w(path);
  w.writeHeader(header);
  for (const auto& e : epochs) w.writeEpoch(e);
  w.flush();
}

}  // namespace imgiv::gnss
