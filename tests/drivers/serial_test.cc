// Serial port, line assembly, the VN-100 protocol (against a fake sensor on a pty) and the GPS
// baud search.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <thread>

#include "drivers/nmea_gps_driver.h"
#include "drivers/sentences.h"
#include "drivers/serial_port.h"
#include "drivers/vn100_driver.h"
#include "tests/test_util.h"

namespace navfuse {
namespace {

using ::navfuse::testing::TempDir;

const std::string kVnymr = WithChecksum(
    "$VNYMR,-015.739,+000.672,-003.275,+0.3535,+0.1071,-0.1040,+00.107,+00.545,-09.926,"
    "+00.000383,+00.000857,+00.000568");

// A pseudo-terminal whose master side the test drives; the slave is what the code opens.
class TestPty {
 public:
  TestPty() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    EXPECT_GE(master_, 0);
    grantpt(master_);
    unlockpt(master_);
    slave_ = ptsname(master_);
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    // Raw from the start so nothing we write is echoed back to us.
    int s = ::open(slave_.c_str(), O_RDWR | O_NOCTTY);
    termios t;
    tcgetattr(s, &t);
    cfmakeraw(&t);
    tcsetattr(s, TCSANOW, &t);
    ::close(s);
  }
  ~TestPty() { CloseMaster(); }
  const std::string& slave() const { return slave_; }
  int master() const { return master_; }
  void Send(const std::string& bytes) {
    ASSERT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void CloseMaster() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  std::string slave_;
};

// A VN-100 on a pty: answers each command line with respond(line) (nothing for ""), and, when
// streaming, sends $VNYMR at 200 Hz in between, as the sensor's async output does.
class FakeSensor {
 public:
  explicit FakeSensor(std::function<std::string(const std::string&)> respond, bool stream = true)
      : respond_(std::move(respond)), stream_(stream), thread_([this] { Run(); }) {}
  ~FakeSensor() {
    quit_ = true;
    thread_.join();
  }
  const std::string& path() const { return pty_.slave(); }
  std::vector<std::string> commands() {
    std::lock_guard<std::mutex> l(mu_);
    return commands_;
  }
  int async_sent() const { return async_sent_; }

 private:
  void Run() {
    std::string pending;
    auto next = std::chrono::steady_clock::now();
    while (!quit_) {
      pollfd p{pty_.master(), POLLIN, 0};
      ::poll(&p, 1, 1);
      char buf[256];
      ssize_t n;
      while ((n = ::read(pty_.master(), buf, sizeof buf)) > 0) {
        for (ssize_t i = 0; i < n; ++i) {
          if (buf[i] == '\n' || buf[i] == '\r') {
            if (pending.empty()) continue;
            {
              std::lock_guard<std::mutex> l(mu_);
              commands_.push_back(pending);
            }
            std::string reply = respond_(pending);
            pending.clear();
            if (!reply.empty()) Write(reply + "\r\n");
          } else {
            pending.push_back(buf[i]);
          }
        }
      }
      if (stream_ && std::chrono::steady_clock::now() >= next) {
        Write(kVnymr + "\r\n");
        ++async_sent_;
        next += std::chrono::milliseconds(5);
      }
    }
  }
  void Write(const std::string& s) {
    // A reader that has not opened the slave yet: the line is simply lost, like on a wire.
    if (::write(pty_.master(), s.data(), s.size()) < 0) return;
  }

  TestPty pty_;
  std::function<std::string(const std::string&)> respond_;
  bool stream_;
  std::atomic<bool> quit_{false};
  std::atomic<int> async_sent_{0};
  std::mutex mu_;
  std::vector<std::string> commands_;
  std::thread thread_;
};

TEST(LineAssemblerTest, SplitsOnCrLfAndKeepsEverythingElse) {
  LineAssembler a(16);
  std::vector<ReceivedLine> out;
  a.Feed("$A*00\r\n$B", 10, &out);
  a.Feed("*01\n\r\n\x01xyz\r", 20, &out);
  a.Feed("0123456789abcdefXY", 30, &out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].text, "$A*00");
  EXPECT_EQ(out[0].t_ns, 10);
  // Stamped when its last byte arrived, not its first.
  EXPECT_EQ(out[1].text, "$B*01");
  EXPECT_EQ(out[1].t_ns, 20);
  EXPECT_EQ(out[2].text, "\x01xyz");
  EXPECT_EQ(out[3].text, "0123456789abcdef");  // cut at max_line_bytes
  EXPECT_EQ(a.TakePartial(), "XY");
  EXPECT_EQ(a.partial_size(), 0u);
}

TEST(SerialPortTest, BaudsAndRawMode) {
  for (int b : {4800, 9600, 115200, 230400, 460800, 921600}) EXPECT_TRUE(IsSupportedBaud(b));
  EXPECT_FALSE(IsSupportedBaud(1234));
  TestPty pty;
  SerialPort port;
  SerialOptions o;
  o.baud = 4800;
  ASSERT_TRUE(port.Open(pty.slave(), o).ok());
  termios t;
  ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
  EXPECT_EQ(cfgetospeed(&t), B4800);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB), 0u);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO), 0u);
  EXPECT_EQ(t.c_iflag & (ICRNL | IXON), 0u);
  ASSERT_TRUE(port.SetBaud(921600).ok());
  ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
  EXPECT_EQ(cfgetispeed(&t), B921600);
  EXPECT_FALSE(port.SetBaud(1234).ok());
  SerialPort bad;
  o.baud = 1234;
  EXPECT_FALSE(bad.Open(pty.slave(), o).ok());
  Status missing = bad.Open("/nonexistent/ttyUSB9", SerialOptions());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/ttyUSB9"), std::string::npos);
}

TEST(SerialPortTest, ReadTimeoutDataHangupAndReopen) {
  TempDir dir;
  const std::string link = dir.File("imu");
  auto pty = std::make_unique<TestPty>();
  ASSERT_EQ(symlink(pty->slave().c_str(), link.c_str()), 0);
  SerialPort port;
  ASSERT_TRUE(port.Open(link, SerialOptions()).ok());
  LineReader reader(&port);
  std::vector<ReceivedLine> lines;

  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(reader.ReadLines(0.15, &lines), ReadOutcome::kTimeout);
  double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.14);
  EXPECT_LT(waited, 0.5);

  // Half a line, a pause, the rest: the stamp is the second part's arrival.
  pty->Send("$GPGGA,1");
  EXPECT_EQ(reader.ReadLines(0.5, &lines), ReadOutcome::kData);
  EXPECT_TRUE(lines.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int64_t before_rest = RealtimeNowNs();
  pty->Send("23*00\r\n");
  EXPECT_EQ(reader.ReadLines(0.5, &lines), ReadOutcome::kData);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, "$GPGGA,123*00");
  EXPECT_GE(lines[0].t_ns, before_rest);
  EXPECT_LT(lines[0].t_ns - before_rest, 50'000'000);

  // Written from the host side.
  ASSERT_TRUE(port.Write("$VNRRG,01*XX\r\n").ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  char buf[64];
  ssize_t n = ::read(pty->master(), buf, sizeof buf);
  ASSERT_GT(n, 0);
  EXPECT_EQ(std::string(buf, n), "$VNRRG,01*XX\r\n");

  // The device goes away (the pty master closes, as a USB adapter does when unplugged).
  pty->CloseMaster();
  std::string error;
  ReadOutcome r = ReadOutcome::kTimeout;
  for (int i = 0; i < 5 && r != ReadOutcome::kClosed; ++i)
    r = reader.ReadLines(0.2, &lines, &error);
  EXPECT_EQ(r, ReadOutcome::kClosed);
  EXPECT_FALSE(error.empty());
  port.Close();
  unlink(link.c_str());
  EXPECT_FALSE(port.Reopen().ok());  // file gone

  // A new device at the same path.
  auto pty2 = std::make_unique<TestPty>();
  ASSERT_EQ(symlink(pty2->slave().c_str(), link.c_str()), 0);
  ASSERT_TRUE(port.Reopen().ok());
  reader.Reset();
  pty2->Send("$GPGGA,2*00\r\n");
  lines.clear();
  EXPECT_EQ(reader.ReadLines(0.5, &lines), ReadOutcome::kData);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, "$GPGGA,2*00");
}

TEST(ChecksumTest, States) {
  EXPECT_EQ(CheckSentenceChecksum(kVnymr), ChecksumState::kGood);
  EXPECT_EQ(CheckSentenceChecksum("junk" + kVnymr), ChecksumState::kGood);
  std::string bad = kVnymr;
  bad[10] = '9';
  EXPECT_EQ(CheckSentenceChecksum(bad), ChecksumState::kBad);
  EXPECT_EQ(CheckSentenceChecksum("$VNRRG,01*XX"), ChecksumState::kUnchecked);
  EXPECT_EQ(CheckSentenceChecksum("$GPGGA,1,2"), ChecksumState::kMissing);
  EXPECT_EQ(CheckSentenceChecksum("no dollar"), ChecksumState::kNoSentence);
}

TEST(Vn100ProtocolTest, CommandsAndErrorCodes) {
  // Checksums worked out by hand (XOR of the bytes between $ and *).
  EXPECT_EQ(VnWriteRegisterCommand(6, "14"), "$VNWRG,06,14*59");
  EXPECT_EQ(VnWriteRegisterCommand(7, "40"), "$VNWRG,07,40*59");
  EXPECT_EQ(VnWriteRegisterCommand(5, "115200"), "$VNWRG,05,115200*58");
  EXPECT_EQ(VnReadRegisterCommand(6), "$VNRRG,06*75");
  EXPECT_EQ(ParseVnError("$VNERR,03*72"), 3);
  EXPECT_EQ(ParseVnError("$VNERR,0C*02"), 12);
  EXPECT_EQ(ParseVnError("$VNERR,12*72"), 12);  // decimal, as older documents write it
  EXPECT_EQ(ParseVnError("$VNERR,FF*00"), 255);
  EXPECT_EQ(ParseVnError("$VNYMR,1,2"), -1);
  EXPECT_STREQ(VnErrorName(3), "invalid checksum");
  EXPECT_STREQ(VnErrorName(7), "invalid parameter");
  EXPECT_STREQ(VnErrorName(12), "insufficient baud rate");
  EXPECT_STREQ(VnErrorName(99), "unknown error");
}

TEST(Vn100EmulatorTest, AnswersLikeTheSensor) {
  Vn100Emulator e;
  EXPECT_EQ(e.Answer("$VNWRG,06,14*59"), "$VNWRG,06,14*59");
  EXPECT_EQ(e.Answer("$VNWRG,07,40*XX"), "$VNWRG,07,40*59");
  EXPECT_EQ(e.Answer("$VNRRG,06*75"), WithChecksum("$VNRRG,06,14"));
  EXPECT_EQ(e.Answer("$VNWRG,06,14*00"), "$VNERR,03*72");  // bad checksum
  EXPECT_EQ(ParseVnError(e.Answer("$VNFOO,1*XX")), 4);
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG*XX")), 5);
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,07,40,1*XX")), 6);
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,07,33*XX")), 7);
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,99,1*XX")), 8);
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,01,X*XX")), 9);
  // 200 Hz of $VNYMR (about 120 bytes each) needs more than 115200 baud, let alone 9600.
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,07,200*XX")), 12);
  EXPECT_EQ(e.Answer("$VNWRG,05,921600*XX"), WithChecksum("$VNWRG,05,921600"));
  EXPECT_EQ(e.Answer("$VNWRG,07,200*XX"), WithChecksum("$VNWRG,07,200"));
  EXPECT_EQ(ParseVnError(e.Answer("$VNWRG,05,9600*XX")), 12);
  EXPECT_EQ(e.baud(), 921600);
  EXPECT_EQ(e.rate_hz(), 200);
  EXPECT_EQ(e.Answer("garbage without a dollar"), "");
  EXPECT_EQ(e.errors_answered(), 9);
}

TEST(Vn100DriverTest, ConfiguresAFakeSensorAndKeepsItsOutput) {
  Vn100Emulator emulator;
  std::mutex mu;
  FakeSensor sensor([&](const std::string& l) {
    std::lock_guard<std::mutex> lock(mu);
    return emulator.Answer(l);
  });
  SerialPort port;
  ASSERT_TRUE(port.Open(sensor.path(), SerialOptions()).ok());
  Vn100Driver driver(&port);
  Vn100Config config;
  config.rate_hz = 100;
  config.baud = 921600;
  std::vector<ReceivedLine> received;
  Status st = driver.Configure(config, &received);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(emulator.rate_hz(), 100);
  EXPECT_EQ(emulator.async_type(), 14);
  EXPECT_EQ(emulator.baud(), 921600);
  EXPECT_EQ(port.baud(), 921600);
  std::vector<std::string> cmds = sensor.commands();
  // A faster baud goes first, so that the higher rate fits; the link is proven at the new baud.
  ASSERT_EQ(cmds.size(), 4u);
  EXPECT_EQ(cmds[0], WithChecksum("$VNWRG,05,921600"));
  EXPECT_EQ(cmds[1], WithChecksum("$VNRRG,05"));
  EXPECT_EQ(cmds[2], "$VNWRG,06,14*59");
  EXPECT_EQ(cmds[3], VnWriteRegisterCommand(7, "100"));
  // The echoes and the async output that came meanwhile are all handed back, and the same
  // reader goes on with the output (how much output arrives during the four transactions
  // depends on the machine's speed: under a sanitizer often none, so it reads on for it).
  size_t echoes = 0, ymr = 0;
  for (const auto& l : received) {
    if (l.text.rfind("$VNWRG,", 0) == 0 || l.text.rfind("$VNRRG,", 0) == 0) ++echoes;
    if (l.text == kVnymr) ++ymr;
  }
  EXPECT_EQ(echoes, 4u);
  for (int i = 0; i < 40 && ymr == 0; ++i) {
    std::vector<ReceivedLine> more;
    std::string error;
    driver.reader().ReadLines(0.05, &more, &error);
    for (const auto& l : more) ymr += l.text == kVnymr;
  }
  EXPECT_GT(ymr, 0u);
}

TEST(Vn100DriverTest, ReportsErrorAnswersByName) {
  Vn100Emulator emulator;
  FakeSensor sensor([&](const std::string& l) { return emulator.Answer(l); });
  SerialPort port;
  ASSERT_TRUE(port.Open(sensor.path(), SerialOptions()).ok());
  Vn100Driver driver(&port);
  Vn100Config config;
  config.rate_hz = 33;  // not a rate the sensor has
  Status st = driver.Configure(config, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("register 7"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("invalid parameter"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find(sensor.path()), std::string::npos) << st.message();

  config.rate_hz = 40;
  config.baud = 9600;  // too slow for 40 Hz of $VNYMR
  st = driver.Configure(config, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("insufficient baud rate"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("register 5"), std::string::npos) << st.message();
  EXPECT_EQ(port.baud(), 115200);  // the port stays where the sensor is
}

TEST(Vn100DriverTest, RetriesAfterAChecksumErrorAndChecksTheEcho) {
  int calls = 0;
  FakeSensor sensor([&](const std::string& l) -> std::string {
    ++calls;
    if (calls == 1) return "$VNERR,03*72";  // line noise hit our command
    if (l.rfind("$VNWRG,07", 0) == 0) return WithChecksum("$VNWRG,07,20");  // wrong value
    return l;
  });
  SerialPort port;
  ASSERT_TRUE(port.Open(sensor.path(), SerialOptions()).ok());
  Vn100Driver driver(&port);
  std::vector<ReceivedLine> received;
  EXPECT_TRUE(driver.WriteRegister(6, "14", &received).ok());
  EXPECT_EQ(calls, 2);
  Status st = driver.WriteRegister(7, "40", &received);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("echo differs"), std::string::npos) << st.message();
}

TEST(Vn100DriverTest, TimesOutOnASilentSensor) {
  FakeSensor sensor([](const std::string&) { return std::string(); });
  SerialPort port;
  ASSERT_TRUE(port.Open(sensor.path(), SerialOptions()).ok());
  Vn100Driver driver(&port);
  driver.set_reply_timeout_s(0.2);
  auto t0 = std::chrono::steady_clock::now();
  Status st = driver.WriteRegister(6, "14", nullptr);
  double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("no answer"), std::string::npos) << st.message();
  EXPECT_GE(waited, 0.38);  // two attempts
  EXPECT_LT(waited, 1.5);
  EXPECT_EQ(sensor.commands().size(), 2u);
}

TEST(NmeaGpsDriverTest, DetectsTheBaudAndKeepsTheLines) {
  TestPty pty;
  NmeaGpsDriver gps;
  NmeaGpsOptions o;
  o.detect_timeout_s = 0.5;
  ASSERT_TRUE(gps.Open(pty.slave(), o).ok());
  EXPECT_EQ(gps.baud(), 4800);
  const std::string gga =
      "$GPGGA,175943.000,4220.2261,N,07105.3687,W,2,05,2.0,10.5,M,-33.8,M,2.0,0000*70";
  pty.Send("\x7f\x13garbage\r\n" + gga + "\r\n");
  std::vector<ReceivedLine> got;
  ASSERT_TRUE(gps.Detect(&got).ok());
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].text, gga);

  // Nothing good at either baud: both are named.
  TestPty silent;
  NmeaGpsDriver none;
  ASSERT_TRUE(none.Open(silent.slave(), o).ok());
  silent.Send("noise\r\n");
  got.clear();
  Status st = none.Detect(&got);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("4800, 9600"), std::string::npos) << st.message();
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(none.detect_dropped_lines(), 1u);

  // A fixed baud opens at that baud and skips the search.
  NmeaGpsDriver fixed;
  o.baud = 9600;
  ASSERT_TRUE(fixed.Open(silent.slave(), o).ok());
  EXPECT_EQ(fixed.baud(), 9600);
  EXPECT_TRUE(fixed.Detect(&got).ok());
}

TEST(Vn100DriverTest, RunsACalibrationScriptAndTheSensorKeepsIt) {
  Vn100Emulator emulator;
  std::mutex mu;
  FakeSensor sensor([&](const std::string& l) {
    std::lock_guard<std::mutex> lock(mu);
    return emulator.Answer(l);
  });
  SerialPort port;
  ASSERT_TRUE(port.Open(sensor.path(), SerialOptions()).ok());
  Vn100Driver driver(&port);
  // Values with more digits than the sensor echoes (it prints 6 decimals).
  const std::string values =
      "1.0412346,0.0301,-0.01,0.0301,0.9712,0.002,-0.01,0.002,1.0001,0.1612345,0.08,-0.22";
  const std::vector<std::string> script = {VnWriteRegisterCommand(23, values),
                                           WithChecksum("$VNWNV")};
  std::vector<std::string> done;
  Status st = driver.RunScript(script, &done, nullptr);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[1], "$VNWNV*57");
  {
    std::lock_guard<std::mutex> lock(mu);
    ASSERT_EQ(emulator.mag_compensation().size(), 12u);
    EXPECT_DOUBLE_EQ(emulator.mag_compensation()[0], 1.0412346);
    EXPECT_DOUBLE_EQ(emulator.mag_compensation()[11], -0.22);
    EXPECT_EQ(emulator.settings_writes(), 1);
  }
  std::string back;
  ASSERT_TRUE(driver.ReadRegister(23, &back, nullptr).ok());
  EXPECT_EQ(back.substr(0, 10), "+1.041235,") << back;  // %+.6f of the value held

  // A script with a broken checksum is refused before anything is sent.
  const size_t sent_before = sensor.commands().size();
  std::string broken = VnWriteRegisterCommand(23, values);
  broken[broken.size() - 1] = broken.back() == '0' ? '1' : '0';
  st = driver.RunScript({broken, WithChecksum("$VNWNV")}, nullptr, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("checksum"), std::string::npos) << st.message();
  EXPECT_EQ(sensor.commands().size(), sent_before);
  // Too few values: the sensor's own refusal, by name.
  st = driver.RunScript({VnWriteRegisterCommand(23, "1,0,0")}, nullptr, nullptr);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("not enough parameters"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("magnetometer compensation"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace navfuse
