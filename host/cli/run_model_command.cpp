// pvn3d run-model: the network of a model file on raw input tensors (safetensors in, safetensors
// out), for checking a converted checkpoint against its PyTorch (host/network_runner.h).
#include <cstdio>
#include <iostream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/output_paths.h"
#include "host/io/files.h"
#include "host/model_file.h"
#include "host/network_runner.h"
#include "host/safetensors.h"
#include "runtime/context.h"
#include "runtime/device_info.h"

namespace pvn3d::cli {

namespace {

int run_model_command(int argc, char** argv) {
  CLI::App app{kRunModelCommand.summary, "pvn3d run-model"};
  configure_app(
      app,
      "inputs: rgb [3, H, W], cloud [3 + F, N], choose [N] (channel-major; outputs seg,\n"
      "  kp, ctr) or PVN3D's rgb [1, 3, H, W], cld_rgb_nrm [1, N, 3 + F], choose [1, 1, N]\n"
      "  (outputs pred_rgbd_seg, pred_kp_of, pred_ctr_of); F32, choose I32 or I64.\n"
      "  Outputs also present in the inputs file are compared with the device's (the\n"
      "  conformance rule: 1e-3 absolute or relative, NMSE <= 1e-7); a difference exits 1.\n" +
          exit_status_footer());
  std::string model_path, inputs_path, out, device;
  app.add_option("--model", model_path, "the model file (.pvn3d)")->type_name("M")->required();
  app.add_option("--inputs", inputs_path, "the input tensors (safetensors)")
      ->type_name("in.safetensors")
      ->required();
  app.add_option("--out", out, "the output tensors (safetensors)")
      ->type_name("out.safetensors")
      ->required();
  app.add_option("--device", device, "device index or name substring (default: PVN3D_DEVICE)")
      ->type_name("D");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  check_outputs({{"--out", out}}, {{"--model", model_path}, {"--inputs", inputs_path}});

  const std::vector<std::byte> bytes = read_file_bytes(inputs_path);
  const SafetensorsFile inputs = parse_safetensors(bytes, inputs_path);
  const Model model = load_model(model_path);
  ContextOptions co = ContextOptions::from_environment();
  if (!device.empty()) {
    co.device = device;
    co.device_origin = "--device";
  }
  Context ctx(co);
  const NetworkRun run = run_network(ctx, model, inputs, inputs_path);

  std::vector<SafetensorsOutput> tensors;
  for (const NamedTensor& t : run.outputs)
    tensors.push_back(
        {t.name, SafetensorsDType::kF32, t.shape, std::as_bytes(std::span<const float>(t.data))});
  const std::vector<std::byte> written = write_safetensors(
      {{"model", model_path},
       {"inputs", inputs_path},
       {"device", ctx.info().name},
       {"layout", run.layout == TensorLayout::kOfficial ? "official" : "channel-major"}},
      tensors);

  std::cout << "device   " << ctx.info().name << " (" << ctx.info().driver_info << ")\n"
            << "model    " << model_path << " (" << model.config.name << ", "
            << model.config.num_classes << " classes), " << run.num_points << " points, "
            << (run.layout == TensorLayout::kOfficial ? "PVN3D's layout" : "channel-major layout")
            << "\n";
  if (!run.ignored.empty()) {
    std::cout << "ignored  " << run.ignored.size() << " other tensors of " << inputs_path << ":";
    for (size_t i = 0; i < run.ignored.size() && i < 8; ++i)
      std::cout << " " << run.ignored[i];
    std::cout << (run.ignored.size() > 8 ? " ..." : "") << "\n";
  }
  bool all_pass = true;
  for (const OutputComparison& c : compare_with_references(run, inputs)) {
    if (!c.shape_ok) {
      std::printf("compare  %-14s the reference in %s has another shape or dtype: FAIL\n",
                  c.name.c_str(), inputs_path.c_str());
      all_pass = false;
      continue;
    }
    std::printf("compare  %-14s n=%zu max_abs=%.2e max_rel=%.2e nmse=%.2e bad=%zu %s\n",
                c.name.c_str(), c.count, c.max_abs, c.max_rel, c.nmse, c.mismatches,
                c.pass ? "PASS" : "FAIL");
    all_pass = all_pass && c.pass;
  }
  write_file_atomically(out, std::span<const uint8_t>(
                                 reinterpret_cast<const uint8_t*>(written.data()), written.size()));
  std::cout << "wrote    " << out << "\n";
  return all_pass ? kExitOk : kExitError;
}

}  // namespace

const Command kRunModelCommand{
    "run-model", "the network alone on raw tensors (safetensors), to compare with PyTorch",
    run_model_command};

}  // namespace pvn3d::cli
