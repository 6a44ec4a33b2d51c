#pragma once
// What a Sentinel-2 L2A product's metadata says about its bands: the satellite, the reflectance
// scaling (QUANTIFICATION_VALUE and, since processing baseline 04.00, BOA_ADD_OFFSET, from
// MTD_MSIL2A.xml), the mean sun and view angles (MTD_TL.xml), and where a SAFE folder keeps its
// 20 m band files. Read with GDAL's XML parser; no other part of the product is needed.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geo/sl2p.h"

namespace hcpp::geo {

struct S2Metadata {
  std::string product_xml;  // MTD_MSIL2A.xml, or "" when not found
  std::string tile_xml;     // MTD_TL.xml, or ""
  std::optional<Satellite> satellite;
  std::string baseline;                      // PROCESSING_BASELINE, e.g. "04.00"
  std::optional<double> quantification;      // BOA_QUANTIFICATION_VALUE (10000)
  std::map<std::string, double> boa_offset;  // band name ("B03") -> BOA_ADD_OFFSET (-1000)
  std::optional<ViewSunAngles> angles;       // mean sun angle, view angles averaged over the bands
};

// Reads the two metadata files (either may be ""). Throws InputError naming a file that is not
// readable XML; fields the file lacks stay empty.
S2Metadata readS2Metadata(const std::string& product_xml, const std::string& tile_xml);

// The metadata of the product that `path` belongs to: a SAFE folder, its MTD_MSIL2A.xml, or any
// file inside it (a band's .jp2 in GRANULE/<tile>/IMG_DATA/R20m/). Looks up the folders above
// `path` for MTD_MSIL2A.xml and, below or above, for the granule's MTD_TL.xml. Both empty when
// `path` is not part of a product (a plain GeoTIFF).
S2Metadata findS2Metadata(const std::string& path);

// The band files of a SAFE folder (or of its MTD_MSIL2A.xml) at 20 m: "B03" ... "B12", "SCL" ->
// the .jp2 in GRANULE/<tile>/IMG_DATA/R20m/. Empty when `path` is not a SAFE folder; throws
// InputError when it is one but has no single granule with R20m files.
std::map<std::string, std::string> safeBandFiles20m(const std::string& path);

// The Sentinel-2 band a file's name gives ("B05" for S2B_..._36_85_B05.tif or T33UUU_..._B05_20m
// .jp2; "B8A", "SCL"; b05 as B05): a token of the stem between non-alphanumerics, in any case.
// Empty when the name gives none, or more than one.
std::string bandNamedInFileName(const std::string& path);

// A plain folder of one file per band (a BigEarthNet patch): band name (bandNamedInFileName) ->
// file, for its GeoTIFF and JPEG 2000 files. Empty when `path` is not a folder or is a SAFE
// product; throws InputError when two files name one of the `wanted` bands (a band not wanted
// may have several: it is left out).
std::map<std::string, std::string> bandFilesInFolder(const std::string& path,
                                                     const std::vector<std::string>& wanted);

// Why a band file looks like Level-1C (top-of-atmosphere) data, which SL2P is not made for: a
// product or folder named MSIL1C, an MTD_MSIL1C.xml above it, or a granule band name with no
// resolution suffix (L1C's T33UUU_20170216T102101_B05.jp2, where L2A's ends _B05_20m.jp2). Empty
// when nothing says so.
std::string levelOneCEvidence(const std::string& path);

}  // namespace hcpp::geo
