#include "retrieval/hloc_descriptors_io.h"

#include <hdf5.h>

#include <set>
#include <string>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

namespace fs = std::filesystem;

namespace {

constexpr const char* kDataset = "global_descriptor";

// Closes an HDF5 handle when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack to stderr by default; proca reports its own one line.
void QuietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string FileImage(const std::string& file_name, const std::vector<NamedDescriptor>& descriptors) {
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // In memory only: nothing is created on disk (no backing store).
  H5Pset_fapl_core(fapl.get(), 1 << 20, 0);
  const Handle file(H5Fcreate(file_name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file.ok()) throw InputError::InFile(file_name, "HDF5 cannot create the file in memory");
  const Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  for (const NamedDescriptor& d : descriptors) {
    const Handle group(H5Gcreate2(file.get(), d.name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) throw InputError::InFile(file_name, "HDF5 cannot create the group " + d.name);
    const hsize_t dims[1] = {static_cast<hsize_t>(d.descriptor.size())};
    const Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    const Handle data(H5Dcreate2(group.get(), kDataset, H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                 H5P_DEFAULT),
                      H5Dclose);
    if (!data.ok() ||
        H5Dwrite(data.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.descriptor.data()) < 0) {
      throw InputError::InFile(file_name, "HDF5 cannot write the descriptor of " + d.name);
    }
  }
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw InputError::InFile(file_name, "HDF5 cannot finish the file");
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  std::string bytes(size > 0 ? static_cast<std::size_t>(size) : 0, '\0');
  if (size <= 0 || H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size) {
    throw InputError::InFile(file_name, "HDF5 cannot give the file's bytes");
  }
  return bytes;
}

struct Visit {
  std::vector<std::string> names;
};

herr_t CollectDescriptorGroups(hid_t, const char* name, const H5L_info_t*, void* data) {
  const std::string link(name);
  const std::string suffix = std::string("/") + kDataset;
  if (link.size() > suffix.size() && link.compare(link.size() - suffix.size(), suffix.size(), suffix) == 0) {
    static_cast<Visit*>(data)->names.push_back(link.substr(0, link.size() - suffix.size()));
  }
  return 0;
}

}  // namespace

std::string HlocGlobalDescriptorsFile(const fs::path& path, const std::vector<NamedDescriptor>& descriptors) {
  std::set<std::string> seen;
  for (const NamedDescriptor& d : descriptors) {
    if (d.name.empty() || d.name.front() == '/' || d.name.back() == '/') {
      throw InputError::InFile(path.string(), "image name '" + d.name + "' cannot name an HDF5 group");
    }
    if (!seen.insert(d.name).second) throw InputError::InFile(path.string(), "image " + d.name + " is listed twice");
    if (d.descriptor.size() != descriptors.front().descriptor.size() || d.descriptor.empty()) {
      throw InputError::InFile(path.string(), "the descriptor of " + d.name + " has " +
                                                  std::to_string(d.descriptor.size()) + " values, the first one's " +
                                                  std::to_string(descriptors.front().descriptor.size()));
    }
  }
  QuietErrors();
  return FileImage(path.string(), descriptors);
}

void WriteHlocGlobalDescriptors(const fs::path& path, const std::vector<NamedDescriptor>& descriptors) {
  WriteFileAtomically(path, HlocGlobalDescriptorsFile(path, descriptors));
}

std::vector<NamedDescriptor> ReadHlocGlobalDescriptors(const fs::path& path) {
  QuietErrors();
  const std::string file_name = path.string();
  if (H5Fis_hdf5(file_name.c_str()) <= 0) throw InputError::InFile(file_name, "not an HDF5 file");
  const Handle file(H5Fopen(file_name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError::InFile(file_name, "HDF5 cannot open the file");
  Visit visit;
  if (H5Lvisit(file.get(), H5_INDEX_NAME, H5_ITER_INC, CollectDescriptorGroups, &visit) < 0) {
    throw InputError::InFile(file_name, "HDF5 cannot list the file's groups");
  }
  std::vector<NamedDescriptor> out;
  for (const std::string& name : visit.names) {
    const std::string dataset = name + "/" + kDataset;
    const Handle data(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
    if (!data.ok()) throw InputError::InFile(file_name, dataset + " is not a dataset");
    const Handle space(H5Dget_space(data.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 2) throw InputError::InFile(file_name, dataset + " is not one row of numbers");
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    if (rank == 2 && dims[0] != 1) throw InputError::InFile(file_name, dataset + " is not one row of numbers");
    NamedDescriptor d{name, std::vector<float>(rank == 1 ? dims[0] : dims[1])};
    if (H5Dread(data.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.descriptor.data()) < 0) {
      throw InputError::InFile(file_name, "HDF5 cannot read " + dataset);
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace proca
