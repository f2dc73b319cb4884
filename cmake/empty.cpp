// Placeholder translation unit for a module whose sources are not written yet.
namespace teleop::detail { [[maybe_unused]] static int empty_translation_unit = 0; }
