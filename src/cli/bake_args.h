// cli/bake_args.h: the bake options as the command line gives them (`bake`
// has them all, `compare` those it shares) and their mapping onto
// BakeOptions. The accepted values of every choice are the option
// vocabulary's names (<litbake/options.h>); every number is read as a
// double and checked by its option's rule (check_number) before it is
// narrowed into its field; then validate() checks the whole. A failure is
// an OptionError, which the command prints as a usage error.
#pragma once

#include "light_args.h"

#include <litbake/bake.h>
#include <litbake/options.h>

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace litbake::cli {

struct BakeArgs {
  std::string shading = "smooth", normals = "auto", materials = "file", fit = "point";
  std::string colors = "uchar", kernel = "exact", ao_mode = "auto", texture = "keep";
  double crease_angle = 30.0, fit_smoothing = 0.0;
  double threads = 0, shadow_samples = 16, ao = 0, ao_distance = 0.0, bounces = 0, bounce_samples = 64;
  double noise = 0.0, max_samples = 1024;
  double error_density = 4.0, max_error = 0.0, max_vertices = 1000000;
  bool shadows = false, write_ao = false, ao_to_alpha = false, measure_error = false, hdr = false;
  bool ascii = false, write_normals = false, force = false, read_outside_folder = false;
  std::string camera;  // "" = none
  LightArgs light;
};

// Every option of `bake` that maps onto BakeOptions, in its help groups.
void add_bake_options(CLI::App* bake, BakeArgs& a);

// The bake options `compare` takes: --crease-angle (its crease variant),
// --measure-error, --error-density, --threads, --lights, --up and
// --read-outside-folder (its --camera is a picture option, view_args.h).
void add_compare_bake_options(CLI::App* compare, BakeArgs& a);

// The long names (without dashes) of the options given on the command line
// of `app`, for idle_options.
std::vector<std::string> given_options(const CLI::App* app);

// `a` as BakeOptions (`given`: given_options), then validate(o, output):
// the first problem, or an empty OptionError.
OptionError bake_options(const BakeArgs& a, const std::vector<std::string>& given, const std::string& output,
                         BakeOptions& o);

}  // namespace litbake::cli
