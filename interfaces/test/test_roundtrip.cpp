// Copyright 2026 Mantis developers. Apache-2.0.
// Round trip of every generated type with random content from fixed seeds:
// random tree -> dynamic encoder -> typed decoder -> typed encoder must give the same bytes,
// and the typed message viewed as a tree must equal both the original tree and the dynamic
// decoder's view of the bytes.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "mantis_interfaces/detail/all_types.hpp"
#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/registry.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "random_message.hpp"

namespace mi = mantis_interfaces;

namespace
{

template<class T>
void round_trip_type(int seeds)
{
  const mi::TypeInfo & info = mi::type_info<T>();
  SCOPED_TRACE(std::string(info.ros_name));
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 rng(static_cast<uint64_t>(seed) * 7919u + info.ros_name.size());
    const mi::DynamicValue tree = mi::testing::random_value(info, rng);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(mi::encode_dynamic(info, tree, bytes).ok());

    T msg;
    const mi::Status st = mi::deserialize(bytes.data(), bytes.size(), msg);
    ASSERT_TRUE(st.ok()) << st.message();

    std::vector<uint8_t> again;
    ASSERT_TRUE(mi::serialize(msg, again).ok());
    EXPECT_EQ(bytes, again) << "seed " << seed;
    EXPECT_EQ(mi::serialized_size(msg), again.size());

    mi::DynamicValue typed_view = mi::DynamicValue::make_struct();
    mi::TypeSupport<T>::to_dynamic(msg, typed_view);
    EXPECT_TRUE(typed_view == tree) << "seed " << seed << "\n" << mi::to_yaml(typed_view)
                                    << "vs\n" << mi::to_yaml(tree);

    mi::DynamicValue decoded;
    ASSERT_TRUE(mi::decode_dynamic(info, bytes.data(), bytes.size(), decoded).ok());
    EXPECT_TRUE(decoded == tree) << "seed " << seed;

    T copy = msg;
    EXPECT_TRUE(copy == msg);
  }
}

template<class T>
void check_metadata()
{
  const mi::TypeInfo & info = mi::type_info<T>();
  SCOPED_TRACE(std::string(info.ros_name));
  const std::string ros(info.ros_name);
  const auto slash1 = ros.find('/');
  const auto slash2 = ros.rfind('/');
  const std::string pkg = ros.substr(0, slash1);
  const std::string kind = ros.substr(slash1 + 1, slash2 - slash1 - 1);
  const std::string name = ros.substr(slash2 + 1);
  EXPECT_EQ(std::string(info.dds_name), pkg + "::" + kind + "::dds_::" + name + "_");
  EXPECT_EQ(std::string(info.short_name), pkg + "/" + name);
  EXPECT_EQ(mi::find_type(info.ros_name), &info);
  EXPECT_EQ(mi::find_type(info.dds_name), &info);
  EXPECT_EQ(info.schema.substr(0, info.definition.find_last_not_of('\n') + 1),
    info.definition.substr(0, info.definition.find_last_not_of('\n') + 1));
}

}  // namespace

TEST(RoundTrip, EveryMessageTypeWithRandomContent)
{
#define MANTIS_ROUND_TRIP(T) round_trip_type<T>(12);
  MANTIS_INTERFACES_FOR_EACH_MESSAGE(MANTIS_ROUND_TRIP)
#undef MANTIS_ROUND_TRIP
}

TEST(RoundTrip, MetadataNamesFollowRos2Conventions)
{
  std::size_t count = 0;
#define MANTIS_META(T) check_metadata<T>(); ++count;
  MANTIS_INTERFACES_FOR_EACH_MESSAGE(MANTIS_META)
#undef MANTIS_META
  EXPECT_EQ(mi::all_types().size(), count);
  EXPECT_GT(count, 130u);
}

TEST(RoundTrip, ServicesRegisterRequestAndResponse)
{
#define MANTIS_SRV(S) \
  { \
    const mi::ServiceInfo & info = mi::ServiceSupport<S>::info(); \
    EXPECT_EQ(info.request, &mi::type_info<S::Request>()); \
    EXPECT_EQ(info.response, &mi::type_info<S::Response>()); \
    EXPECT_EQ(mi::find_service(info.ros_name), &info); \
  }
  MANTIS_INTERFACES_FOR_EACH_SERVICE(MANTIS_SRV)
#undef MANTIS_SRV
  EXPECT_NE(mi::find_service("composition_interfaces/srv/LoadNode"), nullptr);
  EXPECT_NE(mi::find_service("rcl_interfaces/GetParameters"), nullptr);
}
