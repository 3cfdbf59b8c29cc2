#pragma once

// The PCD fields of an annotated cloud (schemas/cloud.md), shared by the writer and the reader.
// Internal to pipeline/cloud.

#include <array>
#include <bit>
#include <tuple>

#include "pipeline/io/pcd.h"

namespace semexp::io::pcd {

// One 4-byte, count-1 field.
struct FieldSpec {
  const char* name;
  char type;  // PCD TYPE: F float, U unsigned
};

// Written in this order; the top-k fields only when the cloud has top-k.
inline constexpr std::array<FieldSpec, 6> kBaseFields = {
    {{"x", 'F'}, {"y", 'F'}, {"z", 'F'}, {"rgb", 'F'}, {"label", 'U'}, {"confidence", 'F'}}};
inline constexpr std::array<FieldSpec, 4> kTopkFields = {
    {{"label_2", 'U'}, {"confidence_2", 'F'}, {"label_3", 'U'}, {"confidence_3", 'F'}}};

static_assert(std::tuple_size_v<decltype(cloud::AnnotatedPoint::label_alt)> * 2 == kTopkFields.size());
static_assert(std::endian::native == std::endian::little, "PCD binary data is little-endian");

}  // namespace semexp::io::pcd
