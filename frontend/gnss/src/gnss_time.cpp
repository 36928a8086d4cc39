#include "imgiv/gnss/gnss_time.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace imgiv::gnss {
namespace {

constexpr std::int64_t kGpsEpochDaysFrom1970 = 3657;  // 1980-01-06

struct LeapEntry {
  int year, month, day;  // UTC date from which GPS-UTC = leap
  int leap;
};
// IERS Bulletin C: GPS-UTC steps since the GPS epoch.
constexpr std::array<LeapEntry, 18> kLeapTable{{
    {1981, 7, 1, 1},  {1982, 7, 1, 2},  {1983, 7, 1, 3},  {1985, 7, 1, 4},  {1988, 1, 1, 5},
    {1990, 1, 1, 6},  {1991, 1, 1, 7},  {1992, 7, 1, 8},  {1993, 7, 1, 9},  {1994, 7, 1, 10},
    {1996, 1, 1, 11}, {1997, 7, 1, 12}, {1999, 1, 1, 13}, {2006, 1, 1, 14}, {2009, 1, 1, 15},
    {2012, 7, 1, 16}, {2015, 7, 1, 17}, {2017, 1, 1, 18},
}};

void civilFromDays(std::int64_t z, int& y, int& m, int& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t yy = static_cast<std::int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yy + (m <= 2));
}

CalendarTime calendarFromGpsWeekTow(int week, double tow) {
  const double day_f = std::floor(tow / kSecondsPerDay);
  double sod = tow - day_f * kSecondsPerDay;
  const std::int64_t days = kGpsEpochDaysFrom1970 + static_cast<std::int64_t>(week) * 7 +
                            static_cast<std::int64_t>(day_f);
  CalendarTime c;
  civilFromDays(days, c.year, c.month, c.day);
  c.hour = static_cast<int>(std::floor(sod / 3600.0));
  sod -= c.hour * 3600.0;
  c.minute = static_cast<int>(std::floor(sod / 60.0));
  c.second = sod - c.minute * 60.0;
  return c;
}

}  // namespace

std::int64_t daysFromCivil(int year, int month, int day) {
  const int y = year - (month <= 2);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * static_cast<unsigned>(month > 2 ? month - 3 : month + 9) + 2) / 5 +
                       static_cast<unsigned>(day) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return static_cast<std::int64_t>(era) * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

GnssTime GnssTime::fromWeekTow(int week, double tow_s) {
  GnssTime t;
  const double wk = std::floor(tow_s / kSecondsPerWeek);
  t.week_ = week + static_cast<int>(wk);
  t.tow_ = tow_s - wk * kSecondsPerWeek;
  if (t.tow_ >= kSecondsPerWeek) {  // rounding at the upper edge
    t.tow_ -= kSecondsPerWeek;
    ++t.week_;
  }
  if (t.tow_ < 0.0) t.tow_ = 0.0;
  return t;
}

GnssTime GnssTime::fromGpsSeconds(double seconds) { return fromWeekTow(0, seconds); }

GnssTime GnssTime::fromNanoseconds(std::int64_t t_ns) {
  constexpr std::int64_t kNsPerWeek = 604800LL * 1000000000LL;
  std::int64_t week = t_ns / kNsPerWeek;
  std::int64_t rem = t_ns % kNsPerWeek;
  if (rem < 0) {
    rem += kNsPerWeek;
    --week;
  }
  const std::int64_t sec = rem / 1000000000LL;
  const std::int64_t ns = rem % 1000000000LL;
  return fromWeekTow(static_cast<int>(week), static_cast<double>(sec) + static_cast<double>(ns) * 1e-9);
}

std::int64_t GnssTime::nanoseconds() const {
  const double sec_floor = std::floor(tow_);
  const std::int64_t ns = std::llround((tow_ - sec_floor) * 1e9);
  return (static_cast<std::int64_t>(week_) * 604800LL + static_cast<std::int64_t>(sec_floor)) *
             1000000000LL + ns;
}

GnssTime GnssTime::fromCalendar(int year, int month, int day, int hour, int minute, double second) {
  const std::int64_t days = daysFromCivil(year, month, day) - kGpsEpochDaysFrom1970;
  const std::int64_t week = (days >= 0 ? days : days - 6) / 7;
  const std::int64_t dow = days - week * 7;
  return fromWeekTow(static_cast<int>(week),
                     static_cast<double>(dow) * kSecondsPerDay + hour * 3600.0 + minute * 60.0 + second);
}

GnssTime GnssTime::fromCalendar(const CalendarTime& c) {
  return fromCalendar(c.year, c.month, c.day, c.hour, c.minute, c.second);
}

int leapSecondsAtUtc(const CalendarTime& utc) {
  const std::int64_t days = daysFromCivil(utc.year, utc.month, utc.day);
  int leap = 0;
  for (const LeapEntry& e : kLeapTable)
    if (days >= daysFromCivil(e.year, e.month, e.day)) leap = e.leap;
  return leap;
}

int leapSecondsAt(const GnssTime& gpst) {
  int leap = 0;
  for (const LeapEntry& e : kLeapTable) {
    // The step happens at 00:00:00 UTC of the date, i.e. at GPST = that UTC + new leap.
    const GnssTime step = GnssTime::fromCalendar(e.year, e.month, e.day, 0, 0, 0.0) + e.leap;
    if (gpst >= step) leap = e.leap;
  }
  return leap;
}

GnssTime GnssTime::fromUtc(const CalendarTime& utc) {
  return fromCalendar(utc) + static_cast<double>(leapSecondsAtUtc(utc));
}

GnssTime GnssTime::fromBdtWeekTow(int bdt_week, double bdt_sow) {
  return fromWeekTow(bdt_week + kBdtWeekOffset, bdt_sow + kGpsMinusBdtSeconds);
}

GnssTime GnssTime::fromGlonassTime(const CalendarTime& glonasst) {
  CalendarTime utc_like = glonasst;
  const GnssTime shifted = fromCalendar(utc_like) - 3.0 * 3600.0;  // UTC calendar as GPST-like
  return fromUtc(shifted.toCalendar());
}

CalendarTime GnssTime::toCalendar() const { return calendarFromGpsWeekTow(week_, tow_); }

CalendarTime GnssTime::toUtc() const {
  const GnssTime u = *this - static_cast<double>(leapSecondsAt(*this));
  return u.toCalendar();
}

CalendarTime GnssTime::toGlonassTime() const {
  const GnssTime u = *this - static_cast<double>(leapSecondsAt(*this)) + 3.0 * 3600.0;
  return u.toCalendar();
}

int GnssTime::bdtWeek() const { return (*this - kGpsMinusBdtSeconds).week() - kBdtWeekOffset; }
double GnssTime::bdtTow() const { return (*this - kGpsMinusBdtSeconds).tow(); }

int GnssTime::dayOfYear() const {
  const CalendarTime c = toCalendar();
  return static_cast<int>(daysFromCivil(c.year, c.month, c.day) - daysFromCivil(c.year, 1, 1)) + 1;
}

GnssTime GnssTime::rounded(double resolution_s) const {
  const double r = std::round(tow_ / resolution_s) * resolution_s;
  return fromWeekTow(week_, r);
}

std::string GnssTime::toString() const {
  const CalendarTime c = rounded(1e-7).toCalendar();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%010.7f GPST", c.year, c.month, c.day,
                c.hour, c.minute, c.second);
  return buf;
}

}  // namespace imgiv::gnss
