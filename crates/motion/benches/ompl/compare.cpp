// OMPL 1.5 RRT-Connect on the problems of crates/motion/benches/planners.rs, with the same analytic
// checkers as its `_sat` variants (same arithmetic, same test order), the same bounds, starts,
// goals (tolerance 1e-6), resolutions and default range, seeds 1000-1029; and the same problems
// with FCL checkers, as an OMPL user with FCL would write them, under the names of the crate's
// parry benches. `--agree` compares each FCL checker with its analytic twin and exits.
//
// The state spaces reproduce the crate's metrics exactly. Motion validation counts segments as
// stock OMPL does (compounds, SE2 included, take the largest per-component count), which is the
// crate's default too; `--whole-space-segments` counts n = ceil(d / (resolution * extent)) over
// the whole space instead, the crate's `SegmentCounting::WholeSpace`. Every solution path is
// re-checked at 4x its segment count (OMPL's `setValidSegmentCountFactor` semantics), and the
// paths with a state the checker rejects are counted. Build and run: see README.md beside this
// file.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

static bool stock_segments = true;
static bool agree = false;
// `Planner::solve(60.0)` checks the time limit from a separate thread (limits of a second or
// more); `--inline-ptc` checks it inline instead (`pr2_compare.cpp`'s default), which the
// tables measured before it do not.
static bool inline_ptc = false;

// ---- geometry: fixtures/mod.rs `OrientedRect`, `rect_hits_aabb`, `rects_overlap` --------------

struct Box { double x0, y0, x1, y1; };
struct Rect { double cx, cy, c, s, hx, hy; };

static inline bool rect_hits_aabb(const Rect &r, const Box &b) {
    double bx = (b.x1 - b.x0) / 2.0, by = (b.y1 - b.y0) / 2.0;
    double dx = (b.x0 + b.x1) / 2.0 - r.cx, dy = (b.y0 + b.y1) / 2.0 - r.cy;
    double ac = std::fabs(r.c), as = std::fabs(r.s);
    if (std::fabs(dx) > bx + r.hx * ac + r.hy * as || std::fabs(dy) > by + r.hx * as + r.hy * ac)
        return false;
    return std::fabs(dx * r.c + dy * r.s) <= r.hx + bx * ac + by * as &&
           std::fabs(-dx * r.s + dy * r.c) <= r.hy + bx * as + by * ac;
}

static inline bool rects_overlap(const Rect &a, const Rect &b) {
    double dx = b.cx - a.cx, dy = b.cy - a.cy;
    double cd = std::fabs(a.c * b.c + a.s * b.s), sd = std::fabs(a.c * b.s - a.s * b.c);
    return std::fabs(dx * a.c + dy * a.s) <= a.hx + b.hx * cd + b.hy * sd &&
           std::fabs(-dx * a.s + dy * a.c) <= a.hy + b.hx * sd + b.hy * cd &&
           std::fabs(dx * b.c + dy * b.s) <= b.hx + a.hx * cd + a.hy * sd &&
           std::fabs(-dx * b.s + dy * b.c) <= b.hy + a.hx * sd + a.hy * cd;
}

// fixtures/mod.rs `SquareChecker`.
static bool square_valid(const std::vector<Box> &boxes, double half, double x, double y, double th) {
    double c = std::cos(th), sn = std::sin(th);
    double wr = half * (std::fabs(c) + std::fabs(sn));
    for (const Box &r : boxes) {
        double cx = (r.x0 + r.x1) / 2.0, cy = (r.y0 + r.y1) / 2.0;
        double hx = (r.x1 - r.x0) / 2.0, hy = (r.y1 - r.y0) / 2.0;
        double dx = cx - x, dy = cy - y;
        if (std::fabs(dx) > hx + wr || std::fabs(dy) > hy + wr) continue;
        double along = std::fabs(dx * c + dy * sn), across = std::fabs(-dx * sn + dy * c);
        if (along <= half + hx * std::fabs(c) + hy * std::fabs(sn) &&
            across <= half + hx * std::fabs(sn) + hy * std::fabs(c))
            return false;
    }
    return true;
}

// fixtures/mod.rs `PlanarChainSat`.
struct Chain {
    double link_length, half_width;
    unsigned joints;
    bool collides(const std::vector<Box> &boxes, double x, double y, double th, const double *q) const {
        Rect links[16];
        double px = x, py = y, angle = th, half = link_length / 2.0;
        for (unsigned i = 0; i < joints; ++i) {
            angle += q[i];
            double s = std::sin(angle), c = std::cos(angle);
            links[i] = Rect{px + half * c, py + half * s, c, s, half, half_width};
            px += link_length * c;
            py += link_length * s;
        }
        for (unsigned i = 0; i < joints; ++i)
            for (unsigned j = i + 2; j < joints; ++j)
                if (rects_overlap(links[i], links[j])) return true;
        for (unsigned i = 0; i < joints; ++i)
            for (const Box &b : boxes)
                if (rect_hits_aabb(links[i], b)) return true;
        return false;
    }
};

// ---- scenes: fixtures/mod.rs `office_scene`, `shelves_scene` -----------------------------------

static std::vector<Box> office_boxes() {
    double t = 0.05;
    return {{0, -t, 12, 0},           {0, 6, 12, 6 + t},          {-t, 0, 0, 6},
            {12, 0, 12 + t, 6},       {4 - t, 0, 4 + t, 4.55},    {4 - t, 5.45, 4 + t, 6},
            {8 - t, 0, 8 + t, 0.55},  {8 - t, 1.45, 8 + t, 6},    {1.5, 2.5, 2.5, 3.5},
            {5.5, 1.0, 6.5, 4.0},     {9.5, 3.0, 11.0, 4.0}};
}

static std::vector<Box> shelves_boxes() {
    return {{0.9, -0.2, 1.9, -0.14}, {0.9, 0.14, 1.9, 0.2}, {-1.9, -0.2, -0.9, -0.14},
            {-1.9, 0.14, -0.9, 0.2}, {-1.9, 1.3, 1.9, 1.4}};
}

static const double BASE_HALF_SIDE = 0.334;
static const unsigned JOINTS = 7;

// ---- FCL twins of the parry checkers: fixtures/mod.rs `BaseChecker`, `PlanarChain` ------------
//
// What an OMPL user with FCL writes: the scene's boxes in a dynamic AABB tree, the robot's boxes as
// collision objects posed per state, `fcl::collide` for the link pairs two or more apart, then the
// manager against each link with early exit. Same 3-D boxes, poses and test order as the parry
// checkers (walls 2 m high centred at z = 1, shelf boards 0.6 m at z = 0, base box 0.5 m
// half-height at z = 0.5, arm mounted at z = 0.8).

struct Box3 { double cx, cy, cz, hx, hy, hz; };

static std::vector<Box3> walls_3d(const std::vector<Box> &boxes, double cz, double hz) {
    std::vector<Box3> out;
    for (const Box &b : boxes)
        out.push_back({(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, cz, (b.x1 - b.x0) / 2, (b.y1 - b.y0) / 2, hz});
    return out;
}

class FclScene {
public:
    explicit FclScene(const std::vector<Box3> &boxes) {
        for (const Box3 &b : boxes) {
            auto shape = std::make_shared<fcl::Boxd>(2 * b.hx, 2 * b.hy, 2 * b.hz);
            fcl::Transform3d tf = fcl::Transform3d::Identity();
            tf.translation() = fcl::Vector3d(b.cx, b.cy, b.cz);
            objects_.push_back(std::make_unique<fcl::CollisionObjectd>(shape, tf));
            objects_.back()->computeAABB();
        }
        std::vector<fcl::CollisionObjectd *> raw;
        for (auto &o : objects_) raw.push_back(o.get());
        manager_.registerObjects(raw);
        manager_.setup();
    }
    bool collides(fcl::CollisionObjectd *robot_part) const {
        fcl::DefaultCollisionData<double> data;
        manager_.collide(robot_part, &data, fcl::DefaultCollisionFunction<double>);
        return data.result.isCollision();
    }

private:
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
    mutable fcl::DynamicAABBTreeCollisionManagerd manager_;
};

static fcl::Transform3d planar_pose(double x, double y, double th, double z) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(x, y, z);
    tf.linear() = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return tf;
}

struct FclBase {
    const FclScene *scene;
    std::unique_ptr<fcl::CollisionObjectd> body;
    explicit FclBase(const FclScene *scene)
        : scene(scene),
          body(std::make_unique<fcl::CollisionObjectd>(
              std::make_shared<fcl::Boxd>(2 * BASE_HALF_SIDE, 2 * BASE_HALF_SIDE, 1.0))) {}
    bool valid(double x, double y, double th) const {
        body->setTransform(planar_pose(x, y, th, 0.5));
        body->computeAABB();
        return !scene->collides(body.get());
    }
};

struct FclChain {
    const FclScene *scene;
    double link_length;
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> links;
    FclChain(const FclScene *scene, unsigned joints, double link_length, double half_width)
        : scene(scene), link_length(link_length) {
        auto shape = std::make_shared<fcl::Boxd>(link_length, 2 * half_width, 2 * half_width);
        for (unsigned i = 0; i < joints; ++i) links.push_back(std::make_unique<fcl::CollisionObjectd>(shape));
    }
    bool collides(const fcl::Transform3d &mount, const double *q) const {
        fcl::Transform3d frame = mount;
        for (size_t i = 0; i < links.size(); ++i) {
            frame = frame * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ());
            links[i]->setTransform(frame * Eigen::Translation3d(link_length / 2, 0, 0));
            links[i]->computeAABB();
            frame = frame * Eigen::Translation3d(link_length, 0, 0);
        }
        fcl::CollisionRequestd request;
        for (size_t i = 0; i < links.size(); ++i)
            for (size_t j = i + 2; j < links.size(); ++j) {
                fcl::CollisionResultd result;
                if (fcl::collide(links[i].get(), links[j].get(), request, result) > 0) return true;
            }
        for (auto &l : links)
            if (scene->collides(l.get())) return true;
        return false;
    }
};

static bool fcl_mobile_arm_valid(const FclBase &base, const FclChain &arm, double x, double y,
                                 double th, const double *q) {
    if (!base.valid(x, y, th)) return false;
    fcl::Transform3d mount = planar_pose(x, y, th, 0.8) * Eigen::Translation3d(BASE_HALF_SIDE - 0.05, 0, 0);
    return !arm.collides(mount, q);
}

// ---- state spaces with the crate's metrics ----------------------------------------------------

// space.rs `circular_difference` and `wrap_into`.
static double circular_difference(double a, double b, double period) {
    double d = b - a;
    d = d - period * std::floor(d / period);  // rem_euclid
    if (d >= period) d -= period;
    return d > period / 2.0 ? d - period : d;
}
static double wrap_into(double v, double low, double period) {
    double w = v - low;
    w = w - period * std::floor(w / period) + low;
    return w >= low + period ? low : w;
}

// SE(2) as OMPL defines it; only the segment count is the crate's.
class Se2Space : public ob::SE2StateSpace {
public:
    unsigned int validSegmentCount(const ob::State *a, const ob::State *b) const override {
        return stock_segments ? ob::SE2StateSpace::validSegmentCount(a, b)
                              : ob::StateSpace::validSegmentCount(a, b);
    }
};

// space.rs `RealVectorSpace` with continuous joints: L2 over wrapped differences, extent with
// half a period per continuous joint.
class JointSpace : public ob::RealVectorStateSpace {
public:
    JointSpace(std::vector<std::pair<double, double>> bounds, std::vector<bool> continuous)
        : ob::RealVectorStateSpace(bounds.size()), continuous_(std::move(continuous)) {
        ob::RealVectorBounds b(bounds.size());
        for (unsigned i = 0; i < bounds.size(); ++i) {
            b.setLow(i, bounds[i].first);
            b.setHigh(i, bounds[i].second);
        }
        setBounds(b);
    }
    double difference(unsigned i, double a, double b) const {
        return continuous_[i] ? circular_difference(a, b, bounds_.high[i] - bounds_.low[i]) : b - a;
    }
    double distance(const ob::State *s1, const ob::State *s2) const override {
        const double *a = s1->as<StateType>()->values, *b = s2->as<StateType>()->values;
        double sum = 0.0;
        for (unsigned i = 0; i < dimension_; ++i) {
            double d = difference(i, a[i], b[i]);
            sum += d * d;
        }
        return std::sqrt(sum);
    }
    void interpolate(const ob::State *from, const ob::State *to, double t, ob::State *out) const override {
        const double *a = from->as<StateType>()->values, *b = to->as<StateType>()->values;
        double *o = out->as<StateType>()->values;
        for (unsigned i = 0; i < dimension_; ++i) {
            double v = a[i] + difference(i, a[i], b[i]) * t;
            o[i] = continuous_[i] ? wrap_into(v, bounds_.low[i], bounds_.high[i] - bounds_.low[i]) : v;
        }
    }
    void enforceBounds(ob::State *state) const override {
        double *v = state->as<StateType>()->values;
        for (unsigned i = 0; i < dimension_; ++i)
            v[i] = continuous_[i] ? wrap_into(v[i], bounds_.low[i], bounds_.high[i] - bounds_.low[i])
                                  : std::clamp(v[i], bounds_.low[i], bounds_.high[i]);
    }
    double getMaximumExtent() const override {
        double sum = 0.0;
        for (unsigned i = 0; i < dimension_; ++i) {
            double w = bounds_.high[i] - bounds_.low[i];
            if (continuous_[i]) w /= 2.0;
            sum += w * w;
        }
        return std::sqrt(sum);
    }

private:
    std::vector<bool> continuous_;
};

// SE(2) + arm, weights 1; only the segment count is the crate's.
class MobileArmSpace : public ob::CompoundStateSpace {
public:
    MobileArmSpace(const ob::StateSpacePtr &base, const ob::StateSpacePtr &arm) {
        addSubspace(base, 1.0);
        addSubspace(arm, 1.0);
        lock();
    }
    unsigned int validSegmentCount(const ob::State *a, const ob::State *b) const override {
        return stock_segments ? ob::CompoundStateSpace::validSegmentCount(a, b)
                              : ob::StateSpace::validSegmentCount(a, b);
    }
};

static std::shared_ptr<Se2Space> office_space() {
    auto space = std::make_shared<Se2Space>();
    ob::RealVectorBounds b(2);
    b.setLow(0, 0); b.setHigh(0, 12);
    b.setLow(1, 0); b.setHigh(1, 6);
    space->setBounds(b);
    return space;
}

static std::shared_ptr<JointSpace> arm_space(bool first_continuous) {
    std::vector<std::pair<double, double>> bounds(JOINTS, {-2.6, 2.6});
    std::vector<bool> continuous(JOINTS, false);
    if (first_continuous) {
        bounds[0] = {-M_PI, M_PI};
        continuous[0] = true;
    }
    return std::make_shared<JointSpace>(bounds, continuous);
}

// ---- validity checkers (one virtual call per state, counted) ---------------------------------

static long checks = 0;

struct Checker : ob::StateValidityChecker {
    std::function<bool(const ob::State *)> f;
    Checker(const ob::SpaceInformationPtr &si, std::function<bool(const ob::State *)> f)
        : ob::StateValidityChecker(si), f(std::move(f)) {}
    bool isValid(const ob::State *s) const override {
        ++checks;
        return f(s);
    }
};

// fixtures/mod.rs `MobileArmSatChecker`.
static bool mobile_arm_valid(const std::vector<Box> &boxes, const Chain &arm, double x, double y,
                             double th, const double *q) {
    if (!square_valid(boxes, BASE_HALF_SIDE, x, y, th)) return false;
    double reach = BASE_HALF_SIDE - 0.05;
    return !arm.collides(boxes, x + reach * std::cos(th), y + reach * std::sin(th), th, q);
}

// ---- problems -----------------------------------------------------------------------------------

struct Problem {
    std::string name;
    ob::StateSpacePtr space;
    double resolution;
    std::function<bool(const ob::State *)> valid;
    std::function<void(ob::State *)> start, goal;
};

static void set_values(ob::State *s, const std::vector<double> &v) {
    std::copy(v.begin(), v.end(), s->as<ob::RealVectorStateSpace::StateType>()->values);
}

static std::vector<double> folded_arm() {
    std::vector<double> q;
    for (unsigned i = 0; i < JOINTS; ++i) q.push_back(i % 2 == 0 ? 2.5 : -2.5);
    return q;
}

static std::vector<Problem> problems() {
    static const std::vector<Box> office = office_boxes(), shelves = shelves_boxes();
    static const Chain shelf_chain{0.25, 0.03, JOINTS}, arm{0.15, 0.03, JOINTS};
    std::vector<Problem> out;

    out.push_back({"office_se2_sat", office_space(), 0.002,
                   [](const ob::State *st) {
                       auto *s = st->as<ob::SE2StateSpace::StateType>();
                       return square_valid(office, BASE_HALF_SIDE, s->getX(), s->getY(), s->getYaw());
                   },
                   [](ob::State *st) {
                       auto *s = st->as<ob::SE2StateSpace::StateType>();
                       s->setXY(1, 1); s->setYaw(0);
                   },
                   [](ob::State *st) {
                       auto *s = st->as<ob::SE2StateSpace::StateType>();
                       s->setXY(11, 5); s->setYaw(M_PI / 2);
                   }});

    out.push_back({"shelves_7dof_sat", arm_space(true), 0.001,
                   [](const ob::State *st) {
                       const double *q = st->as<ob::RealVectorStateSpace::StateType>()->values;
                       return !shelf_chain.collides(shelves, 0, 0, 0, q);
                   },
                   [](ob::State *st) { set_values(st, std::vector<double>(JOINTS, 0.0)); },
                   [](ob::State *st) {
                       std::vector<double> g(JOINTS, 0.0);
                       g[0] = M_PI - 1e-9;
                       set_values(st, g);
                   }});

    // The base stays at (1, 1, 0); only the arm moves.
    out.push_back({"office_arm_only_sat", arm_space(false), 0.001,
                   [](const ob::State *st) {
                       const double *q = st->as<ob::RealVectorStateSpace::StateType>()->values;
                       return mobile_arm_valid(office, arm, 1, 1, 0, q);
                   },
                   [](ob::State *st) { set_values(st, folded_arm()); },
                   [](ob::State *st) { set_values(st, std::vector<double>(JOINTS, 0.0)); }});

    auto mobile = std::make_shared<MobileArmSpace>(office_space(), arm_space(false));
    out.push_back({"mobile_arm_10d_sat", mobile, 0.001,
                   [](const ob::State *st) {
                       auto *c = st->as<ob::CompoundState>();
                       auto *b = c->as<ob::SE2StateSpace::StateType>(0);
                       const double *q = c->as<ob::RealVectorStateSpace::StateType>(1)->values;
                       return mobile_arm_valid(office, arm, b->getX(), b->getY(), b->getYaw(), q);
                   },
                   [](ob::State *st) {
                       auto *c = st->as<ob::CompoundState>();
                       auto *b = c->as<ob::SE2StateSpace::StateType>(0);
                       b->setXY(1, 1); b->setYaw(0);
                       set_values(c->components[1], folded_arm());
                   },
                   [](ob::State *st) {
                       auto *c = st->as<ob::CompoundState>();
                       auto *b = c->as<ob::SE2StateSpace::StateType>(0);
                       b->setXY(10, 1.5); b->setYaw(0);
                       set_values(c->components[1], std::vector<double>(JOINTS, 0.0));
                   }});

    // The parry problems' FCL twins (names of the crate's parry benches).
    static const FclScene office_fcl(walls_3d(office, 1.0, 1.0)), shelves_fcl(walls_3d(shelves, 0.0, 0.3));
    static const FclBase base_fcl(&office_fcl);
    static const FclChain shelf_chain_fcl(&shelves_fcl, JOINTS, 0.25, 0.03), arm_fcl(&office_fcl, JOINTS, 0.15, 0.03);
    const size_t analytic = out.size();
    for (size_t i = 0; i < analytic; ++i) {
        Problem p = out[i];
        p.name = p.name.substr(0, p.name.size() - 4);  // drop "_sat"
        out.push_back(p);
    }
    out[analytic].valid = [](const ob::State *st) {
        auto *s = st->as<ob::SE2StateSpace::StateType>();
        return base_fcl.valid(s->getX(), s->getY(), s->getYaw());
    };
    out[analytic + 1].valid = [](const ob::State *st) {
        const double *q = st->as<ob::RealVectorStateSpace::StateType>()->values;
        return !shelf_chain_fcl.collides(fcl::Transform3d::Identity(), q);
    };
    out[analytic + 2].valid = [](const ob::State *st) {
        const double *q = st->as<ob::RealVectorStateSpace::StateType>()->values;
        return fcl_mobile_arm_valid(base_fcl, arm_fcl, 1, 1, 0, q);
    };
    out[analytic + 3].valid = [](const ob::State *st) {
        auto *c = st->as<ob::CompoundState>();
        auto *b = c->as<ob::SE2StateSpace::StateType>(0);
        const double *q = c->as<ob::RealVectorStateSpace::StateType>(1)->values;
        return fcl_mobile_arm_valid(base_fcl, arm_fcl, b->getX(), b->getY(), b->getYaw(), q);
    };
    return out;
}

// How much finer than planning a solution's re-check steps (as the crate's bench re-checks).
static const unsigned RECHECK_FACTOR = 4;

// Whether `path` has a state `p.valid` rejects when each segment is divided into RECHECK_FACTOR
// times the space's segment count (not counted as planning checks).
static bool fails_recheck(const Problem &p, const og::PathGeometric &path) {
    ob::State *st = p.space->allocState();
    bool fails = false;
    for (size_t i = 0; i + 1 < path.getStateCount() && !fails; ++i) {
        const ob::State *a = path.getState(i), *b = path.getState(i + 1);
        unsigned steps = p.space->validSegmentCount(a, b) * RECHECK_FACTOR;
        for (unsigned j = 1; j < steps && !fails; ++j) {
            p.space->interpolate(a, b, double(j) / steps, st);
            fails = !p.valid(st);
        }
    }
    p.space->freeState(st);
    return fails;
}

int main(int argc, char **argv) {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    std::vector<std::string> only;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--stock-segments") == 0) stock_segments = true;
        else if (std::strcmp(argv[i], "--whole-space-segments") == 0) stock_segments = false;
        else if (std::strcmp(argv[i], "--agree") == 0) agree = true;
        else if (std::strcmp(argv[i], "--inline-ptc") == 0) inline_ptc = true;
        else only.emplace_back(argv[i]);
    }
    std::vector<Problem> all = problems();
    if (agree) {
        // Each FCL checker against its analytic twin (exact here) on random states.
        ompl::RNG::setSeed(7);
        for (size_t i = 0; i < all.size() / 2; ++i) {
            const Problem &sat = all[i], &fcl_twin = all[i + all.size() / 2];
            auto sampler = sat.space->allocStateSampler();
            ob::State *st = sat.space->allocState();
            int disagree = 0, invalid = 0;
            const int samples = 4000;
            for (int k = 0; k < samples; ++k) {
                sampler->sampleUniform(st);
                bool a = sat.valid(st), b = fcl_twin.valid(st);
                disagree += a != b;
                invalid += !a;
            }
            sat.space->freeState(st);
            std::printf("%20s vs %-16s: %d of %d states disagree (%d invalid)\n", sat.name.c_str(),
                        fcl_twin.name.c_str(), disagree, samples, invalid);
        }
        return 0;
    }
    const int runs = 30;
    for (Problem &p : all) {
        if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
        std::vector<double> times;
        std::vector<long> plan_checks;
        long total_checks = 0;
        int failing = 0;
        double total_time = 0.0, longest_segment = 0.0;
        for (int seed = 0; seed < runs; ++seed) {
            ompl::RNG::setSeed(1000 + seed);
            og::SimpleSetup ss(p.space);
            auto si = ss.getSpaceInformation();
            ss.setStateValidityChecker(std::make_shared<Checker>(si, p.valid));
            si->setStateValidityCheckingResolution(p.resolution);
            ob::ScopedState<> start(p.space), goal(p.space);
            p.start(start.get());
            p.goal(goal.get());
            ss.setStartAndGoalStates(start, goal, 1e-6);
            ss.setPlanner(std::make_shared<og::RRTConnect>(si));
            ss.setup();
            longest_segment = p.space->getLongestValidSegmentLength();
            checks = 0;
            auto t0 = std::chrono::steady_clock::now();
            ob::PlannerStatus solved =
                inline_ptc ? ss.getPlanner()->solve(ob::timedPlannerTerminationCondition(60.0))
                           : ss.getPlanner()->ob::Planner::solve(60.0);
            double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (solved != ob::PlannerStatus::EXACT_SOLUTION) {
                std::printf("%s: unsolved for seed %d\n", p.name.c_str(), 1000 + seed);
                continue;
            }
            times.push_back(dt);
            failing += fails_recheck(p, ss.getSolutionPath());
            plan_checks.push_back(checks);
            total_checks += checks;
            total_time += dt;
        }
        if (times.empty()) continue;
        std::sort(times.begin(), times.end());
        std::sort(plan_checks.begin(), plan_checks.end());
        std::printf("ompl %20s: median %9.3f ms | %6.2f M validity checks/s | median %7ld checks | "
                    "segment %.5f | %2d fail a %ux re-check (%zu seeds%s)\n",
                    p.name.c_str(), times[times.size() / 2] * 1e3, total_checks / total_time / 1e6,
                    plan_checks[plan_checks.size() / 2], longest_segment, failing, RECHECK_FACTOR,
                    times.size(), stock_segments ? ", stock segment counts" : ", whole-space segment counts");
    }
}
