#pragma once
// GPS time (GPST) as a value type: integer GPS week and seconds of week, exact to well below a
// nanosecond (the seconds of week stay in [0, 604800), where a double resolves ~1e-10 s).
// Other time scales are offsets from GPST (IS-GPS-200 20.3.3.5.2.4, BDS ICD 5.1.3, GLONASS ICD 3.3.3):
//   UTC     = GPST - leapSeconds (GPS-UTC, 18 s since 2017-01-01)
//   BDT     = GPST - 14 s (BDT week 0 starts at GPS week 1356)
//   GLONASST = UTC + 3 h
//   GST (Galileo) = GPST (the GGTO, a few ns, is ignored)
#include <compare>
#include <cstdint>
#include <string>

namespace imgiv::gnss {

/// A calendar date and time of day in some time scale (the scale is the caller's to know).
struct CalendarTime {
  int year = 1980;
  int month = 1;
  int day = 6;
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

inline constexpr double kSecondsPerWeek = 604800.0;
inline constexpr double kSecondsPerDay = 86400.0;
/// GPST - BDT in seconds (BDS-SIS-ICD-B1I 5.1.3).
inline constexpr double kGpsMinusBdtSeconds = 14.0;
/// GPS week of the BDT epoch 2006-01-01 00:00:00 UTC.
inline constexpr int kBdtWeekOffset = 1356;

class GnssTime {
 public:
  GnssTime() = default;  // the GPS epoch 1980-01-06 00:00:00 GPST

  static GnssTime fromWeekTow(int week, double tow_s);
  /// Seconds since the GPS epoch (a double resolves ~0.2 microseconds at 2020 dates).
  static GnssTime fromGpsSeconds(double seconds);
  /// Integer nanoseconds since the GPS epoch (the dataset t_ns convention).
  static GnssTime fromNanoseconds(std::int64_t t_ns);
  /// A calendar date in GPST (as RINEX epochs in GPS time).
  static GnssTime fromCalendar(const CalendarTime& gpst);
  static GnssTime fromCalendar(int year, int month, int day, int hour, int minute, double second);
  /// A calendar date in UTC, converted with the leap second table.
  static GnssTime fromUtc(const CalendarTime& utc);
  /// BeiDou time week and seconds of week.
  static GnssTime fromBdtWeekTow(int bdt_week, double bdt_sow);
  /// GLONASS time (UTC(SU) + 3 h) as a calendar date.
  static GnssTime fromGlonassTime(const CalendarTime& glonasst);

  int week() const { return week_; }
  double tow() const { return tow_; }
  double gpsSeconds() const { return week_ * kSecondsPerWeek + tow_; }
  /// Rounded to the nearest nanosecond.
  std::int64_t nanoseconds() const;

  CalendarTime toCalendar() const;  // GPST calendar
  CalendarTime toUtc() const;
  CalendarTime toGlonassTime() const;
  int bdtWeek() const;
  double bdtTow() const;

  /// Day of year (1..366) of the GPST calendar date.
  int dayOfYear() const;

  /// This time rounded to a multiple of resolution_s (e.g. 1e-7 for RINEX epochs).
  GnssTime rounded(double resolution_s) const;

  /// Difference in seconds, exact to the resolution of the seconds of week.
  double operator-(const GnssTime& other) const {
    return (week_ - other.week_) * kSecondsPerWeek + (tow_ - other.tow_);
  }
  GnssTime operator+(double seconds) const { return fromWeekTow(week_, tow_ + seconds); }
  GnssTime operator-(double seconds) const { return fromWeekTow(week_, tow_ - seconds); }
  GnssTime& operator+=(double seconds) { return *this = *this + seconds; }
  GnssTime& operator-=(double seconds) { return *this = *this - seconds; }

  auto operator<=>(const GnssTime& other) const = default;
  bool operator==(const GnssTime& other) const = default;

  /// "2020-06-03 03:02:27.0040000 GPST"
  std::string toString() const;

 private:
  int week_ = 0;
  double tow_ = 0.0;  // in [0, 604800)
};

/// GPS - UTC in seconds at a GPST instant (table of IERS leap seconds since 1980; 18 s since 2017).
int leapSecondsAt(const GnssTime& gpst);
/// GPS - UTC at a UTC calendar date.
int leapSecondsAtUtc(const CalendarTime& utc);

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
std::int64_t daysFromCivil(int year, int month, int day);

}  // namespace imgiv::gnss
