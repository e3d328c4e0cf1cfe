// Tests of the HDF5 wrapper (core/Hdf5.hpp): round trips of every supported object, the
// column append/truncate cycle, reading the common length, and the messages of failures.
#include "core/Hdf5.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace hdf5 = gavel::hdf5;

namespace {
std::string scratchFile(const std::string& stem) {
  const auto dir = std::filesystem::temp_directory_path() / "gavel_tests_analysis";
  std::filesystem::create_directories(dir);
  return (dir / (stem + ".h5")).string();
}
} // namespace

TEST_CASE("hdf5: attributes, groups and fixed datasets round-trip", "[hdf5]") {
  const std::string name = scratchFile("hdf5_roundtrip");
  {
    hdf5::File file = hdf5::File::create(name);
    file.writeAttribute("format", "gavel-run");
    file.writeAttribute("format_version", 1);
    file.writeAttribute("seed", std::int64_t{-42});
    hdf5::Group sample = file.createGroup("sample");
    sample.writeAttribute("porosity0", 0.159);
    sample.writeAttribute("N", 6374);
    sample.writeAttribute("N", 6375); // replacing an attribute is allowed
    sample.writeDataset<double>("radius", {0.8e-3, 1.0e-3, 1.2e-3}, "m", "disk radii");
    const std::vector<double> positions = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
    sample.writeDataset2D("position0", positions.data(), 3, 2, "m", "positions");
    sample.writeDataset<std::int32_t>("ids", {1, 2, 3}, "1", "ids");
    file.writeStringDataset("config/toml", "[sample]\nN = 6374\n", "resolved configuration");
    file.createGroup("deep/er/group"); // intermediate groups are created
  }
  hdf5::File file = hdf5::File::open(name, hdf5::Access::ReadOnly);
  CHECK(file.readAttribute<std::string>("format") == "gavel-run");
  CHECK(file.readAttribute<std::int64_t>("format_version") == 1);
  CHECK(file.readAttribute<double>("format_version") == 1.0); // numeric conversion
  CHECK(file.readAttribute<std::int64_t>("seed") == -42);
  CHECK(file.exists("deep/er/group"));
  CHECK_FALSE(file.exists("deep/missing/group"));
  CHECK(file.isGroup("sample"));
  CHECK_FALSE(file.isDataset("sample"));
  CHECK(file.members() == std::vector<std::string>{"config", "deep", "sample"});
  hdf5::Group sample = file.openGroup("sample");
  CHECK(sample.readAttribute<std::int64_t>("N") == 6375);
  CHECK(sample.readAttribute<double>("porosity0") == 0.159);
  const std::vector<std::string> attributes = sample.attributeNames();
  CHECK(attributes == std::vector<std::string>{"N", "porosity0"});
  hdf5::Dataset radius = sample.openDataset("radius");
  CHECK(radius.unit() == "m");
  CHECK(radius.readAttribute<std::string>("description") == "disk radii");
  CHECK(radius.read<double>() == std::vector<double>{0.8e-3, 1.0e-3, 1.2e-3});
  hdf5::Dataset position = file.openDataset("/sample/position0");
  CHECK(position.shape() == std::vector<hsize_t>{3, 2});
  CHECK(position.read<double>()[5] == 5.0);
  CHECK(sample.openDataset("ids").read<std::int64_t>() == std::vector<std::int64_t>{1, 2, 3});
  CHECK(file.openDataset("config/toml").readString() == "[sample]\nN = 6374\n");
}

TEST_CASE("hdf5: extendible columns append, truncate and reopen", "[hdf5]") {
  const std::string name = scratchFile("hdf5_columns");
  {
    hdf5::File file = hdf5::File::create(name);
    auto energy = file.createColumn<double>("catalog/energy_drop", "J", "Delta U", 2);
    auto step = file.createColumn<std::int64_t>("catalog/step0", "1", "onset step", 2);
    energy.append({1.0, 2.0, 3.0});
    energy.append(4.0);
    step.append(std::vector<std::int64_t>{10, 20, 30, 40, 50});
    CHECK(energy.size() == 4);
    step.truncate(3);
    CHECK(step.size() == 3);
    file.flush();
  }
  {
    hdf5::File file = hdf5::File::open(name, hdf5::Access::ReadWrite);
    auto energy = file.openColumn<double>("catalog/energy_drop");
    energy.append(5.0);
    CHECK(energy.unit() == "J");
  }
  hdf5::File file = hdf5::File::open(name, hdf5::Access::ReadOnly);
  auto energy = file.openDataset("catalog/energy_drop");
  CHECK(energy.read<double>() == std::vector<double>{1, 2, 3, 4, 5});
  CHECK(energy.readRows<double>(2) == std::vector<double>{1, 2});
  CHECK(file.openDataset("catalog/step0").read<double>() == std::vector<double>{10, 20, 30});
  CHECK_THROWS_WITH(energy.readRows<double>(9),
                    Catch::Contains("catalog/energy_drop") && Catch::Contains("only 5 rows"));
}

TEST_CASE("hdf5: deflated columns keep their values through append, truncate and reopen",
          "[hdf5]") {
  const std::string name = scratchFile("hdf5_deflate");
  // a slowly varying stress: the bytes of equal significance repeat, so shuffle + deflate shrink
  // it; 2500 rows in chunks of 1024 end in a partly filled chunk
  std::vector<double> stress(2500);
  for (std::size_t i = 0; i < stress.size(); ++i) stress[i] = 1e5 + 0.25 * static_cast<double>(i);
  {
    hdf5::File file = hdf5::File::create(name);
    auto column = file.createColumn<double>("timeseries/stress_y", "N/m", "sigma_y", 1024, 1);
    column.append(stress.data(), 1000);
    file.flush(); // the first chunk written partly filled, then again when full
    column.append(stress.data() + 1000, 1500);
    column.truncate(1800);                    // a resume cuts back to its checkpoint ...
    column.append(stress.data() + 1800, 700); // ... and writes the same rows again
    CHECK_THROWS_WITH(file.createColumn<double>("timeseries/bad", "1", "", 16, 10),
                      Catch::Contains("timeseries/bad") && Catch::Contains("0..9, got 10"));
  }
  hdf5::File file = hdf5::File::open(name, hdf5::Access::ReadOnly);
  const auto column = file.openDataset("timeseries/stress_y");
  CHECK(column.read<double>() == stress);
  CHECK(column.chunkRows() == 1024);
  if (hdf5::deflateAvailable()) {
    CHECK(column.deflateLevel() == 1);
    CHECK(column.shuffled());
    CHECK(column.storedBytes() < stress.size() * sizeof(double) / 2);
  } else {
    CHECK(column.deflateLevel() == 0);
  }
  CHECK(hdf5::storedChunkBound(8192, 0) == 8192);
  CHECK(hdf5::storedChunkBound(8192, 1) >=
        (hdf5::deflateAvailable() ? 8192 + 8192 / 1000 + 12 : 8192));
}

TEST_CASE("hdf5: failures throw gavel::Error naming file, object and problem", "[hdf5]") {
  const std::string name = scratchFile("hdf5_errors");
  {
    hdf5::File file = hdf5::File::create(name);
    file.createGroup("catalog");
    file.writeAttribute("format", "gavel-run");
    file.writeDataset<double>("fixed", {1.0}, "1", "not extendible");
  }
  hdf5::File file = hdf5::File::open(name, hdf5::Access::ReadOnly);
  CHECK_THROWS_AS(file.openDataset("catalog/none"), gavel::Error);
  CHECK_THROWS_WITH(file.openDataset("catalog/none"), Catch::Contains("catalog/none") &&
                                                          Catch::Contains(name) &&
                                                          Catch::Contains("no such dataset"));
  CHECK_THROWS_WITH(file.readAttribute<double>("format"), Catch::Contains("not a number"));
  CHECK_THROWS_WITH(file.readAttribute<std::string>("missing"),
                    Catch::Contains("'missing'") && Catch::Contains("HDF5:"));
  CHECK_THROWS_WITH(file.openColumn<double>("fixed"), Catch::Contains("not chunked"));
  CHECK_THROWS_WITH(hdf5::File::open(name + ".absent", hdf5::Access::ReadOnly),
                    Catch::Contains("no such file"));
  const std::string text = scratchFile("hdf5_not_hdf5");
  std::ofstream(text) << "this is not an HDF5 file\n";
  CHECK_FALSE(hdf5::File::isHdf5(text));
  CHECK_THROWS_WITH(hdf5::File::open(text, hdf5::Access::ReadOnly),
                    Catch::Contains("not an HDF5 file"));
  // Writing into a read-only file fails with HDF5's reason.
  CHECK_THROWS_WITH(file.createGroup("new"), Catch::Contains("cannot create group '/new'"));
}
