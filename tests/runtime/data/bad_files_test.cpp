// Damaged and malformed files are rejected with messages naming the file and the key.
#include "tamper.hpp"
#include "temp_dir.hpp"

using namespace tess::data;
using namespace tess::data::testing;

namespace {

class BadFile : public DataTest {
 protected:
  void SetUp() override {
    DataTest::SetUp();
    path_ = file("d.hdf5");
    write(path_, 3, {40, 24, 24});
  }
  std::string open_error() const {
    return error_of([&] { Dataset::open(path_); });
  }
  std::string path_;
};

}  // namespace

TEST_F(BadFile, TruncatedAtSeveralLengths) {
  const auto size = std::filesystem::file_size(path_);
  const std::string good = file("good.hdf5");
  std::filesystem::copy_file(path_, good);
  for (std::uintmax_t length : {std::uintmax_t{0}, std::uintmax_t{7}, std::uintmax_t{100},
                                std::uintmax_t{2000}, size / 2, size - 1}) {
    std::filesystem::copy_file(good, path_, std::filesystem::copy_options::overwrite_existing);
    truncate_file(path_, length);
    const std::string msg = open_error();
    SCOPED_TRACE("length " + std::to_string(length) + ": " + msg);
    if (length < 8) {
      EXPECT_EQ(msg, path_ + ": not an HDF5 file (no HDF5 signature found)");
    } else {
      EXPECT_EQ(msg, path_ + ": the file is truncated: " + std::to_string(length) + " of " +
                         std::to_string(size) + " bytes (an interrupted write or copy)");
    }
  }
}

TEST_F(BadFile, NotHdf5) {
  std::ofstream(path_, std::ios::trunc) << "demo_0,actions\n1,2,3\n";
  EXPECT_EQ(open_error(), path_ + ": not an HDF5 file (no HDF5 signature found)");
  EXPECT_EQ(error_of([&] { Dataset::open(file("nope.hdf5")); }),
            file("nope.hdf5") + ": no such file");
}

TEST_F(BadFile, CorruptImageChunkFailsThatDemosRead) {
  auto [addr, size] = chunk_location(path_, "data/demo_1/obs/agentview_image", 2);
  overwrite(path_, addr + size / 2, 16, '\x5a');
  Dataset ds = Dataset::open(path_);  // the metadata is intact
  EXPECT_NO_THROW(ds.read(0));
  EXPECT_NO_THROW(ds.read(1, false));
  EXPECT_EQ(error_of([&] { ds.read(1); }),
            path_ +
                ": data/demo_1/obs/agentview_image: cannot read the data "
                "(data error detected by Fletcher32 checksum)");
}

TEST_F(BadFile, CorruptLowDimensionalChunkIsCaughtToo) {
  auto [addr, size] = chunk_location(path_, "data/demo_2/obs/object", 0);
  overwrite(path_, addr + size / 3, 8, '\x00');
  Dataset ds = Dataset::open(path_);
  EXPECT_NE(
      error_of([&] { ds.read(2, false); }).find(path_ + ": data/demo_2/obs/object: cannot read"),
      std::string::npos);
}

// Whatever bytes are hit, the outcome is a DataError or the original data, never wrong data.
TEST_F(BadFile, OverwrittenBytesNeverGiveWrongData) {
  const auto size = std::filesystem::file_size(path_);
  const std::string good = file("good.hdf5");
  std::filesystem::copy_file(path_, good);
  std::vector<DemoRecord> original;
  {
    Dataset ds = Dataset::open(good);
    for (int i = 0; i < ds.size(); ++i) original.push_back(ds.read(i));
  }
  int rejected = 0;
  for (int k = 1; k < 20; ++k) {
    std::filesystem::copy_file(good, path_, std::filesystem::copy_options::overwrite_existing);
    overwrite(path_, size * k / 20, 32, static_cast<char>(0xa5));
    try {
      Dataset ds = Dataset::open(path_);
      for (int i = 0; i < ds.size(); ++i) {
        DemoRecord r = ds.read(i);
        EXPECT_TRUE(r.actions == original[i].actions && r.object == original[i].object &&
                    r.agentview_image == original[i].agentview_image &&
                    r.robot0_eye_in_hand_image == original[i].robot0_eye_in_hand_image)
            << "offset " << size * k / 20 << " demo " << i;
      }
    } catch (const DataError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path_ + ": ", 0), 0u) << e.what();
      ++rejected;
    }
  }
  // The 1.10 format checksums the metadata too, so in practice every hit is caught.
  EXPECT_GE(rejected, 17);
}

TEST_F(BadFile, MissingKey) {
  edit(path_, [](hid_t f) { H5Ldelete(f, "data/demo_1/obs/robot0_eef_quat", H5P_DEFAULT); });
  EXPECT_EQ(open_error(), path_ + ": data/demo_1/obs/robot0_eef_quat: missing");
}

TEST_F(BadFile, MissingMask) {
  edit(path_, [](hid_t f) { H5Ldelete(f, "mask", H5P_DEFAULT); });
  EXPECT_EQ(open_error(), path_ + ": mask: missing");
}

TEST_F(BadFile, WrongDtype) {
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "data/demo_2/actions", H5P_DEFAULT);
    std::vector<double> a(40 * 7, 0.0);
    Handle g(H5Gopen2(f, "data/demo_2", H5P_DEFAULT));
    write_array(g, "actions", Dtype::float64, {40, 7}, a.data(), {40, 7}, 0,
                Where{path_, "data/demo_2"});
  });
  EXPECT_EQ(open_error(), path_ + ": data/demo_2/actions: expected float32, found float64");
}

TEST_F(BadFile, WrongShapes) {
  const Where w{path_, "data/demo_1"};
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "data/demo_1/obs/object", H5P_DEFAULT);
    std::vector<double> o(39 * 28, 0.0);
    Handle g(H5Gopen2(f, "data/demo_1", H5P_DEFAULT));
    write_array(g, "obs/object", Dtype::float64, {39, 28}, o.data(), {39, 28}, 0, w);
  });
  EXPECT_EQ(open_error(),
            path_ + ": data/demo_1/obs/object: expected 40 rows like actions, found 39");

  write(path_, 3, {40, 24, 24});
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "data/demo_2/obs/object", H5P_DEFAULT);
    std::vector<double> o(40 * 27, 0.0);
    Handle g(H5Gopen2(f, "data/demo_2", H5P_DEFAULT));
    write_array(g, "obs/object", Dtype::float64, {40, 27}, o.data(), {40, 27}, 0, w);
  });
  EXPECT_EQ(
      open_error(),
      path_ + ": data/demo_2/obs/object: expected shape (40, 28) like data/demo_0, found (40, 27)");

  write(path_, 3, {40, 24, 24});
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "data/demo_0/obs/robot0_eef_pos", H5P_DEFAULT);
    std::vector<double> o(40 * 4, 0.0);
    Handle g(H5Gopen2(f, "data/demo_0", H5P_DEFAULT));
    write_array(g, "obs/robot0_eef_pos", Dtype::float64, {40, 4}, o.data(), {40, 4}, 0, w);
  });
  EXPECT_EQ(open_error(),
            path_ + ": data/demo_0/obs/robot0_eef_pos: expected shape (40, 3), found (40, 4)");
}

TEST_F(BadFile, CamerasOfDifferentSizes) {
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "data/demo_0/obs/robot0_eye_in_hand_image", H5P_DEFAULT);
    std::vector<std::uint8_t> pixels(40 * 12 * 12 * 3, 7);
    Handle g(H5Gopen2(f, "data/demo_0", H5P_DEFAULT));
    write_array(g, "obs/robot0_eye_in_hand_image", Dtype::uint8, {40, 12, 12, 3}, pixels.data(),
                {10, 12, 12, 3}, 4, Where{path_, "data/demo_0"});
  });
  EXPECT_EQ(open_error(), path_ +
                              ": data/demo_0/obs/robot0_eye_in_hand_image: expected shape "
                              "(40, 24, 24, 3), found (40, 12, 12, 3)");
}

TEST_F(BadFile, WrongNumSamples) {
  edit(path_, [&](hid_t f) {
    Handle g(H5Gopen2(f, "data/demo_1", H5P_DEFAULT));
    H5Adelete(g, "num_samples");
    write_int(g, "num_samples", 39, Where{path_, "data/demo_1"});
  });
  EXPECT_EQ(open_error(), path_ + ": data/demo_1: num_samples is 39 but actions has 40 rows");
}

TEST_F(BadFile, WrongTotal) {
  edit(path_, [&](hid_t f) {
    Handle g(H5Gopen2(f, "data", H5P_DEFAULT));
    H5Adelete(g, "total");
    write_int(g, "total", 121, Where{path_, "data"});
  });
  EXPECT_EQ(open_error(), path_ + ": data: total is 121 but the demos hold 120 samples");
}

TEST_F(BadFile, MaskNamingAMissingDemo) {
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "mask/train", H5P_DEFAULT);
    Handle g(H5Gopen2(f, "mask", H5P_DEFAULT));
    write_byte_strings(g, "train", {"demo_0", "demo_1", "demo_7"}, Where{path_, "mask"});
  });
  EXPECT_EQ(open_error(), path_ + ": mask/train: names 'demo_7', which is not in data");
}

TEST_F(BadFile, MaskLeavingADemoOut) {
  edit(path_, [&](hid_t f) {
    H5Ldelete(f, "mask/train", H5P_DEFAULT);
    Handle g(H5Gopen2(f, "mask", H5P_DEFAULT));
    write_byte_strings(g, "train", {"demo_0", "demo_2"}, Where{path_, "mask"});
  });
  EXPECT_EQ(open_error(), path_ + ": mask: demo_1 is in neither mask/train nor mask/valid");
}

TEST_F(BadFile, StrayMemberOfData) {
  edit(path_,
       [](hid_t f) { Handle(H5Gcreate2(f, "data/extra", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)); });
  EXPECT_EQ(open_error(),
            path_ + ": data/extra: unexpected member: robomimic expects only demo_N groups");
}

TEST_F(BadFile, MissingAttribute) {
  edit(path_, [](hid_t f) {
    Handle g(H5Gopen2(f, "data/demo_2", H5P_DEFAULT));
    H5Adelete(g, "seed");
  });
  EXPECT_EQ(open_error(), path_ + ": data/demo_2: missing attribute 'seed'");
}
