#pragma once
// The traversal methods and their stable ids (DESIGN §2). Host only.
#include <string>
#include <string_view>
#include <vector>

#include "raycode/traverse/method_id.hpp"

namespace raycode {


std::string_view method_id(Method m);
// Throws raycode::Error naming the valid ids when the id is unknown.
Method parse_method(std::string_view id);
// Every method, brute first.
std::vector<Method> all_methods();
// "all" → every method; otherwise a comma-separated list of ids.
std::vector<Method> parse_method_list(std::string_view list);

enum class Builder { Sah, Median, Sbvh };
std::string_view builder_id(Builder b);  // "sah", "median", "sbvh"
Builder parse_builder(std::string_view id);

enum class HitMode { Closest, Any };
std::string_view hit_mode_id(HitMode m);  // "closest", "any"
HitMode parse_hit_mode(std::string_view id);

}  // namespace raycode
