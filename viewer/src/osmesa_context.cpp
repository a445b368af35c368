// Off-screen GL through OSMesa (Mesa's llvmpipe on the CPU). The context renders into the
// renderer's own framebuffer objects; the small OSMesa colour buffer is only there because
// OSMesaMakeCurrent needs one.
#include <vector>

#include "fog/viewer/gl_context.hpp"
#include "gl_functions.hpp"
#include "osmesa_backend.hpp"

namespace fog::viewer {
namespace {

constexpr int kDummyBufferSizePx = 16;

void* osmesa_loader(const char* name, void* /*user*/) { return osmesa::get_proc_address(name); }

class OsMesaContext final : public GlContext {
 public:
  explicit OsMesaContext(void* context) : context_(context), buffer_(kDummyBufferSizePx * kDummyBufferSizePx * 4) {}
  ~OsMesaContext() override { osmesa::destroy_context(context_); }

  Status init() {
    if (Status s = make_current(); !s) return s;
    auto gl = load_gl_functions(osmesa_loader, nullptr, "OSMesa");
    if (!gl) return gl.error();
    gl_ = *gl;
    description_ = "OSMesa: " + describe_gl(gl_);
    return {};
  }

  Status make_current() override {
    if (!osmesa::make_current(context_, buffer_.data(), kDummyBufferSizePx, kDummyBufferSizePx)) {
      return Error("OSMesa: OSMesaMakeCurrent failed");
    }
    return {};
  }
  const GlFunctions& gl() const override { return gl_; }
  const std::string& description() const override { return description_; }

 private:
  void* context_;
  std::vector<unsigned char> buffer_;
  GlFunctions gl_;
  std::string description_;
};

}  // namespace

Result<std::unique_ptr<GlContext>> create_offscreen_context(const OffscreenOptions& options) {
  void* raw = osmesa::create_context(options.gl_major, options.gl_minor);
  if (!raw) {
    return Error("OSMesa: cannot create an OpenGL " + std::to_string(options.gl_major) + "." +
                 std::to_string(options.gl_minor) + " core context (is libOSMesa built with llvmpipe?)");
  }
  auto context = std::make_unique<OsMesaContext>(raw);
  if (Status s = context->init(); !s) return s.error();
  return std::unique_ptr<GlContext>(std::move(context));
}

}  // namespace fog::viewer
