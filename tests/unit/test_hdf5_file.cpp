// The HDF5 layer: every dataset and attribute kind round-trips bit for bit, and every failure
// is an exception that names the file and the object (never a crash or a message on stderr).
#include "dem/io/hdf5_file.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using namespace dem::io;
namespace fs = std::filesystem;

using calidem::test::TempDir;

namespace {

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// The message of the Hdf5Error that f throws ("" if it throws none).
template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const Hdf5Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

} // namespace

TEST_CASE("hdf5: every dataset and attribute kind round-trips bit for bit") {
  TempDir dir;
  const std::string path = dir.file("round_trip.h5");
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> odd{0.1,
                                -0.0,
                                1e-310,
                                -inf,
                                inf,
                                std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::max()};
  const std::vector<double> table{1, 2, 3, 4, 5, 6, 7.5, 8.25, 9.125};
  const std::vector<std::int32_t> ints{-2147483647 - 1, -1, 0, 1, 2147483647};
  const std::vector<std::int64_t> longs{std::numeric_limits<std::int64_t>::min(), 0, 42,
                                        std::numeric_limits<std::int64_t>::max()};
  const std::string json = "{\"k1\": 1e5, \"name\": \"Fe ore \xc2\xb5m\"}"; // UTF-8 survives
  const double normal[3] = {0, 0.6, 0.8};
  {
    Hdf5File f = Hdf5File::create(path);
    Hdf5Group root = f.root();
    root.set_attribute("title", "a test");
    Hdf5Group g = root.create_group("series/inner"); // a missing parent is made
    g.set_attribute("empty", "");
    g.set_attribute("normal", std::span<const double>(normal));
    g.set_attribute("number", 1.0);
    g.set_attribute("number", 2.5); // replaced
    g.set_attribute("word", "short");
    g.set_attribute("word", "a longer word"); // replaced by a different size

    Hdf5Dataset a1 = g.create_appendable("a1", ElementType::float64, 0, 2); // chunks of 2 rows
    a1.set_attribute("unit", "s");
    for (double v : odd) a1.append(std::span<const double>(&v, 1));
    Hdf5Dataset a2 = g.create_appendable("a2", ElementType::float64, 3, 4);
    a2.append(std::span<const double>(table.data(), 3));
    a2.append(std::span<const double>(table.data() + 3, 6)); // two rows at once
    Hdf5Dataset ai = g.create_appendable("ai", ElementType::int32);
    ai.append(std::span<const std::int32_t>(ints));
    Hdf5Dataset al = g.create_appendable("al", ElementType::int64, 2);
    al.append(std::span<const std::int64_t>(longs));
    g.create_appendable("never", ElementType::float64, 3); // stays at 0 rows

    root.write_dataset("fixed/d1", std::span<const double>(odd));
    root.write_dataset("fixed/d2", std::span<const double>(table), 3).set_attribute("unit", "m");
    root.write_dataset("fixed/i1", std::span<const std::int32_t>(ints));
    root.write_dataset("fixed/l2", std::span<const std::int64_t>(longs), 2);
    root.write_dataset("fixed/none", std::span<const double>(), 3); // 0 x 3
    root.write_string("text", json);
    root.write_string("blank", "");
    // Creation order, not name order: readers list members as they were made.
    root.create_group("z_first");
    root.create_group("a_second");
    f.flush();
  }
  const Hdf5File f = Hdf5File::open(path);
  const Hdf5Group root = f.root();
  CHECK(root.string_attribute("title") == "a test");
  const Hdf5Group g = f.group("series/inner");
  CHECK(g.path() == "/series/inner");
  CHECK(g.string_attribute("empty").empty());
  CHECK(g.double_array_attribute("normal") == std::vector<double>{0, 0.6, 0.8});
  CHECK(g.double_attribute("number") == 2.5);
  CHECK(g.string_attribute("word") == "a longer word");
  CHECK(g.has_attribute("word"));
  CHECK_FALSE(g.has_attribute("missing"));
  CHECK(g.attribute_names() == std::vector<std::string>{"empty", "normal", "number", "word"});

  const Hdf5Dataset a1 = g.open_dataset("a1");
  CHECK(a1.shape() == std::vector<std::size_t>{odd.size()});
  CHECK(a1.columns() == 1);
  CHECK(a1.element_type() == ElementType::float64);
  CHECK(same_bits(a1.read<double>(), odd)); // NaN, -0, denormals, infinities included
  CHECK(a1.string_attribute("unit") == "s");
  const Hdf5Dataset a2 = g.open_dataset("a2");
  CHECK(a2.shape() == std::vector<std::size_t>{3, 3});
  CHECK(same_bits(a2.read<double>(), table));
  CHECK(same_bits(g.open_dataset("ai").read<std::int32_t>(), ints));
  CHECK(g.open_dataset("ai").element_type() == ElementType::int32);
  CHECK(same_bits(g.open_dataset("al").read<std::int64_t>(), longs));
  CHECK(g.open_dataset("al").shape() == std::vector<std::size_t>{2, 2});
  CHECK(g.open_dataset("never").shape() == std::vector<std::size_t>{0, 3});
  CHECK(g.open_dataset("never").read<double>().empty());

  CHECK(same_bits(f.dataset("fixed/d1").read<double>(), odd));
  CHECK(f.dataset("fixed/d2").shape() == std::vector<std::size_t>{3, 3});
  CHECK(same_bits(f.dataset("fixed/d2").read<double>(), table));
  CHECK(f.dataset("fixed/d2").string_attribute("unit") == "m");
  CHECK(same_bits(f.dataset("fixed/i1").read<std::int32_t>(), ints));
  CHECK(same_bits(f.dataset("fixed/l2").read<std::int64_t>(), longs));
  CHECK(f.dataset("fixed/none").shape() == std::vector<std::size_t>{0, 3});
  CHECK(f.dataset("text").is_string());
  CHECK(f.dataset("text").read_string() == json);
  CHECK(f.dataset("blank").read_string().empty());

  CHECK(root.contains("series/inner/a1"));
  CHECK_FALSE(root.contains("series/nothing/a1")); // a missing parent is an answer, not an error
  CHECK(root.children() ==
        std::vector<std::string>{"series", "fixed", "text", "blank", "z_first", "a_second"});
}

TEST_CASE("hdf5: errors name the file and the object") {
  TempDir dir;
  const std::string path = dir.file("errors.h5");
  {
    Hdf5File f = Hdf5File::create(path);
    Hdf5Group g = f.root().create_group("g");
    g.write_dataset("d", std::span<const double>(std::vector<double>{1, 2, 3}));
    g.create_appendable("rows", ElementType::float64, 3);
    g.set_attribute("s", "text");

    std::string e = error_of([&] {
      g.create_group("g2").create_group("g3");
      g.create_group("g2");
    });
    CHECK(contains(e, path));
    CHECK(contains(e, "/g/g2"));
    e = error_of([&] {
      const double row[2] = {1, 2};
      g.open_dataset("rows").append(std::span<const double>(row));
    });
    CHECK(contains(e, "/g/rows"));
    CHECK(contains(e, "rows of 3"));
    e = error_of([&] {
      const double v[2] = {1, 2};
      g.open_dataset("d").write(std::span<const double>(v)); // holds 3
    });
    CHECK(contains(e, "/g/d"));
    e = error_of([&] {
      const double v[1] = {1};
      g.open_dataset("d").append(std::span<const double>(v)); // fixed size: not appendable
    });
    CHECK(contains(e, "/g/d"));
    CHECK(contains(e, "appendable"));
  }
  CHECK(contains(error_of([&] { Hdf5File::create(path, false); }), path)); // exists: refused

  const Hdf5File f = Hdf5File::open(path);
  const Hdf5Group g = f.group("g");
  std::string e = error_of([&] { f.group("g/missing"); });
  CHECK(contains(e, path));
  CHECK(contains(e, "/g/missing"));
  CHECK(contains(e, "no such group"));
  e = error_of([&] { g.open_dataset("nothing"); });
  CHECK(contains(e, path));
  CHECK(contains(e, "/g/nothing"));
  e = error_of([&] { g.open_group("d"); }); // a dataset is not a group
  CHECK(contains(e, "/g/d"));
  e = error_of([&] { g.string_attribute("missing"); });
  CHECK(contains(e, "/g attribute missing"));
  e = error_of([&] { g.double_attribute("s"); }); // a string is not a number
  CHECK(contains(e, "/g attribute s"));
  e = error_of([&] { g.open_dataset("d").read<std::int32_t>(); }); // no silent conversion
  CHECK(contains(e, "/g/d"));
  CHECK(contains(e, "float64"));
  e = error_of([&] { g.open_dataset("d").read_string(); });
  CHECK(contains(e, "not a string"));
  // Read-only: HDF5 refuses, and its reason comes with the message.
  e = error_of([&] { f.group("g").set_attribute("new", 1.0); });
  CHECK(contains(e, path));
  CHECK(contains(e, "/g attribute new"));

  e = error_of([&] { Hdf5File::open(dir.file("absent.h5")); });
  CHECK(contains(e, "absent.h5"));
  CHECK(contains(e, "no such file"));
  e = error_of([&] { Hdf5File::create(dir.file("no/such/folder.h5")); });
  CHECK(contains(e, "no/such/folder.h5"));
}

TEST_CASE("hdf5: a file that is not HDF5, or is cut short, gives an exception, not a crash") {
  TempDir dir;
  const std::string text = dir.file("not.h5");
  std::ofstream(text) << "time,energy\n0,1\n";
  std::string e = error_of([&] { Hdf5File::open(text); });
  CHECK(contains(e, text));
  CHECK(contains(e, "not an HDF5 file"));

  // A real file truncated after its signature: HDF5 accepts the signature, then fails to read.
  const std::string whole = dir.file("whole.h5"), cut = dir.file("cut.h5");
  {
    Hdf5File f = Hdf5File::create(whole);
    f.root().write_dataset("d", std::span<const double>(std::vector<double>(1000, 1.0)));
  }
  fs::copy_file(whole, cut);
  fs::resize_file(cut, 600);
  e = error_of([&] {
    const Hdf5File f = Hdf5File::open(cut);
    f.dataset("d").read<double>();
  });
  CHECK(contains(e, cut));

  std::ofstream(dir.file("empty.h5")).close();
  CHECK(contains(error_of([&] { Hdf5File::open(dir.file("empty.h5")); }), "not an HDF5 file"));
}

TEST_CASE("hdf5: the caller's HDF5 error printing setting is left as it was") {
  H5E_auto2_t before = nullptr;
  void* before_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &before, &before_data);
  TempDir dir;
  CHECK_THROWS_AS(Hdf5File::open(dir.file("absent.h5")), Hdf5Error);
  {
    Hdf5File f = Hdf5File::create(dir.file("x.h5"));
    CHECK_THROWS_AS(f.root().open_dataset("missing"), Hdf5Error);
    f.root().create_group("g");
    CHECK_THROWS_AS(f.root().create_group("g"), Hdf5Error); // exists already
  }
  H5E_auto2_t after = nullptr;
  void* after_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &after, &after_data);
  CHECK((after == before)); // function pointers: compared outside doctest's expression decomposition
  CHECK(after_data == before_data);
}
