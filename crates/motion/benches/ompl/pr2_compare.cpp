// OMPL 1.5 RRT-Connect with an FCL 0.7 checker on the PR2 cases of the office fixtures and the
// shelf, as written out by `cargo run --release -p stamp-core --example ompl_export` (one file per fixture;
// the format is described in that example). The checker is what an OMPL user with FCL writes:
// forward kinematics of the PR2 in C++ (Eigen) from the exported joints, each link's boxes,
// cylinders and spheres as fcl::CollisionObjects posed per state, the scene in a
// DynamicAABBTreeCollisionManager queried per moving shape, then the self-collision pairs the
// crate's exact checker tests (the same list), each through an AABB overlap test and
// fcl::collide. Links the case does not move are posed once.
//
// The spaces reproduce the crate's metrics as compare.cpp does (SE(2) as OMPL's own, the arm as
// a RealVectorStateSpace whose continuous joints wrap, L2 over shortest differences and half a
// period in the extent; base+arm as a compound of the two, weights 1), with OMPL's stock
// segment counting, the exported resolution and range, GoalState tolerance 1e-6, seeds
// 1000-1029, and the time limit checked inline (see `threaded_ptc`). Every solution is
// re-checked at 4x its segment count. `--agree` instead compares the FCL checker with the
// exported verdicts of the crate's exact checker (and prints the closest contact of each
// disagreement) and exits. `--kind KIND` (base, arm or base+arm; repeatable) plans only those
// kinds, as `OMPL_EXPORT_ONLY` restricts the example.
//
// Build and run: see README.md beside this file.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

// ---- the exported file ----------------------------------------------------------------------

enum class JointType { Root, Base, Fixed, Revolute, Continuous, Prismatic };

struct LinkDef {
    std::string name;
    int parent;
    JointType type;
    int variable;  // -1 for none
    double multiplier, offset;
    Eigen::Isometry3d origin;
    Eigen::Vector3d axis;
};

struct ShapeDef {
    int link;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    Eigen::Isometry3d offset;
};

struct Component {
    bool se2;
    std::vector<double> low, high;
    std::vector<bool> wraps;
};

struct AgreeState {
    bool valid;
    std::vector<double> full;
};

struct CaseDef {
    std::string name, kind, fixture;
    std::vector<Component> components;
    std::vector<int> moving, scene_links, moved_links;
    std::vector<std::pair<int, int>> pairs;
    std::vector<double> start, goal;
    double resolution = 0, range = 0;
    std::vector<AgreeState> states;
};

struct Obstacle {
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    Eigen::Isometry3d pose;
};

struct Export {
    int state_dim = 0;
    std::vector<LinkDef> links;
    std::vector<ShapeDef> shapes;
    std::vector<Obstacle> obstacles;
    std::vector<CaseDef> cases;
};

// Translation, then the quaternion as w x y z.
static Eigen::Isometry3d read_pose(std::istream &in) {
    double x, y, z, w, qx, qy, qz;
    in >> x >> y >> z >> w >> qx >> qy >> qz;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::Quaterniond(w, qx, qy, qz).normalized().toRotationMatrix();
    p.translation() = Eigen::Vector3d(x, y, z);
    return p;
}

template <class T> static std::vector<T> read_list(std::istream &in) {
    size_t n;
    in >> n;
    std::vector<T> v(n);
    for (T &x : v) in >> x;
    return v;
}

static std::shared_ptr<fcl::CollisionGeometryd> read_geometry(std::istream &in) {
    std::string type;
    in >> type;
    if (type == "box") {
        double hx, hy, hz;
        in >> hx >> hy >> hz;
        return std::make_shared<fcl::Boxd>(2 * hx, 2 * hy, 2 * hz);
    }
    if (type == "cylinder") {
        double r, hh;
        in >> r >> hh;
        return std::make_shared<fcl::Cylinderd>(r, 2 * hh);
    }
    if (type == "sphere") {
        double r;
        in >> r;
        return std::make_shared<fcl::Sphered>(r);
    }
    throw std::runtime_error("unknown shape " + type);
}

static LinkDef read_link(std::istream &in) {
    static const std::map<std::string, JointType> types = {
        {"root", JointType::Root},         {"base", JointType::Base},
        {"fixed", JointType::Fixed},       {"revolute", JointType::Revolute},
        {"continuous", JointType::Continuous}, {"prismatic", JointType::Prismatic}};
    LinkDef l;
    int index;
    std::string type;
    in >> index >> l.name >> l.parent >> type >> l.variable >> l.multiplier >> l.offset;
    l.type = types.at(type);
    l.origin = read_pose(in);
    in >> l.axis.x() >> l.axis.y() >> l.axis.z();
    return l;
}

static Component read_component(const std::string &tag, std::istream &in) {
    Component c;
    c.se2 = tag == "se2";
    if (c.se2) {
        c.low.resize(2);
        c.high.resize(2);
        in >> c.low[0] >> c.high[0] >> c.low[1] >> c.high[1];
        return c;
    }
    size_t n;
    in >> n;
    for (size_t i = 0; i < n; ++i) {
        double lo, hi;
        int w;
        in >> lo >> hi >> w;
        c.low.push_back(lo);
        c.high.push_back(hi);
        c.wraps.push_back(w != 0);
    }
    return c;
}

// One case's lines, from `case` to `end`.
static CaseDef read_case(std::istream &file, std::istringstream &header) {
    CaseDef c;
    header >> c.name >> c.kind;
    c.fixture = c.name.substr(0, c.name.find(':'));
    std::string line;
    while (std::getline(file, line)) {
        std::istringstream in(line);
        std::string tag;
        in >> tag;
        if (tag == "end") break;
        if (tag == "se2" || tag == "joints") c.components.push_back(read_component(tag, in));
        else if (tag == "moving") c.moving = read_list<int>(in);
        else if (tag == "start") c.start = read_list<double>(in);
        else if (tag == "goal") c.goal = read_list<double>(in);
        else if (tag == "resolution") in >> c.resolution;
        else if (tag == "range") in >> c.range;
        else if (tag == "scene_links") c.scene_links = read_list<int>(in);
        else if (tag == "moved_links") c.moved_links = read_list<int>(in);
        else if (tag == "pairs") {
            size_t n;
            in >> n;
            c.pairs.resize(n);
            for (auto &p : c.pairs) in >> p.first >> p.second;
        } else if (tag == "state") {
            AgreeState s;
            int v;
            in >> v;
            s.valid = v != 0;
            double x;
            while (in >> x) s.full.push_back(x);
            c.states.push_back(std::move(s));
        }
    }
    return c;
}

static Export read_export(const std::string &path) {
    std::ifstream file(path);
    if (!file) throw std::runtime_error("cannot read " + path);
    Export e;
    std::string line;
    while (std::getline(file, line)) {
        std::istringstream in(line);
        std::string tag;
        in >> tag;
        if (tag == "state_dim") in >> e.state_dim;
        else if (tag == "link") e.links.push_back(read_link(in));
        else if (tag == "shape") {
            ShapeDef s;
            in >> s.link;
            s.geometry = read_geometry(in);
            s.offset = read_pose(in);
            e.shapes.push_back(s);
        } else if (tag == "obstacle") {
            Obstacle o;
            o.geometry = read_geometry(in);
            o.pose = read_pose(in);
            e.obstacles.push_back(o);
        } else if (tag == "case") e.cases.push_back(read_case(file, in));
    }
    return e;
}

// ---- the FCL checker ------------------------------------------------------------------------

class FclScene {
public:
    explicit FclScene(const std::vector<Obstacle> &obstacles) {
        for (const Obstacle &o : obstacles) {
            objects_.push_back(std::make_unique<fcl::CollisionObjectd>(o.geometry, o.pose));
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
    const std::vector<std::unique_ptr<fcl::CollisionObjectd>> &objects() const { return objects_; }

private:
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
    mutable fcl::DynamicAABBTreeCollisionManagerd manager_;
};

// The link's pose in its parent's frame: the crate's `RobotModel::local_pose`.
static Eigen::Isometry3d local_pose(const LinkDef &l, const double *q) {
    double value = l.variable >= 0 ? l.multiplier * q[l.variable] + l.offset : 0.0;
    switch (l.type) {
    case JointType::Root: return Eigen::Isometry3d::Identity();
    case JointType::Base:
        return l.origin * Eigen::Translation3d(q[0], q[1], 0.0) *
               Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitZ());
    case JointType::Revolute:
    case JointType::Continuous: return l.origin * Eigen::AngleAxisd(value, l.axis);
    case JointType::Prismatic: return l.origin * Eigen::Translation3d(l.axis * value);
    case JointType::Fixed: break;
    }
    return l.origin;
}

// One case's checker: links outside `moved_links` keep the start's poses.
class Pr2Checker {
public:
    Pr2Checker(const Export &e, const CaseDef &c, const FclScene *scene)
        : e_(e), c_(c), scene_(scene), full_(c.start), world_(e.links.size()),
          link_shapes_(e.links.size()) {
        for (const ShapeDef &s : e.shapes) {
            link_shapes_[s.link].push_back(objects_.size());
            objects_.push_back(std::make_unique<fcl::CollisionObjectd>(s.geometry));
        }
        std::vector<int> all(e.links.size());
        for (size_t i = 0; i < all.size(); ++i) all[i] = i;
        pose(all, c.start.data());
    }

    // Whether the full state `q` is collision-free, scene first, then the self pairs.
    bool valid(const double *q) const {
        pose(c_.moved_links, q);
        for (int link : c_.scene_links)
            for (size_t s : link_shapes_[link])
                if (scene_->collides(objects_[s].get())) return false;
        fcl::CollisionRequestd request;
        for (auto [a, b] : c_.pairs)
            for (size_t sa : link_shapes_[a])
                for (size_t sb : link_shapes_[b]) {
                    const auto *oa = objects_[sa].get(), *ob = objects_[sb].get();
                    if (!oa->getAABB().overlap(ob->getAABB())) continue;
                    fcl::CollisionResultd result;
                    if (fcl::collide(oa, ob, request, result) > 0) return false;
                }
        return true;
    }

    // For a disagreement: the closest pair or scene contact the checks test at `q`, by FCL's
    // signed distance (a grazing contact is a rounding question, a large one a mirror error).
    std::pair<double, std::string> closest(const double *q) const {
        pose(c_.moved_links, q);
        std::pair<double, std::string> best{INFINITY, ""};
        fcl::DistanceRequestd request;
        request.enable_signed_distance = true;
        auto measure = [&](const fcl::CollisionObjectd *a, const fcl::CollisionObjectd *b,
                           const std::string &what) {
            fcl::DistanceResultd result;
            fcl::distance(a, b, request, result);
            if (result.min_distance < best.first) best = {result.min_distance, what};
        };
        for (int link : c_.scene_links)
            for (size_t s : link_shapes_[link])
                for (size_t o = 0; o < scene_->objects().size(); ++o)
                    measure(objects_[s].get(), scene_->objects()[o].get(),
                            e_.links[link].name + " / obstacle " + std::to_string(o));
        for (auto [a, b] : c_.pairs)
            for (size_t sa : link_shapes_[a])
                for (size_t sb : link_shapes_[b])
                    measure(objects_[sa].get(), objects_[sb].get(),
                            e_.links[a].name + " / " + e_.links[b].name);
        return best;
    }

    // The moving components of an OMPL state written into the full state, then `valid`.
    bool valid_state(const ob::State *st) const {
        write_full(c_, st, full_.data());
        return valid(full_.data());
    }

    // OMPL state -> full state (moving variables in the exported order).
    static void write_full(const CaseDef &c, const ob::State *st, double *full) {
        size_t k = 0;
        for (size_t i = 0; i < c.components.size(); ++i) {
            const ob::State *part =
                c.components.size() == 1 ? st : st->as<ob::CompoundState>()->components[i];
            if (c.components[i].se2) {
                auto *s = part->as<ob::SE2StateSpace::StateType>();
                full[c.moving[k++]] = s->getX();
                full[c.moving[k++]] = s->getY();
                full[c.moving[k++]] = s->getYaw();
            } else {
                const double *v = part->as<ob::RealVectorStateSpace::StateType>()->values;
                for (size_t j = 0; j < c.components[i].low.size(); ++j) full[c.moving[k++]] = v[j];
            }
        }
    }

private:
    // World poses of `links` (ascending, so parents come first) and of their shapes.
    void pose(const std::vector<int> &links, const double *q) const {
        for (int i : links) {
            const LinkDef &l = e_.links[i];
            world_[i] = l.parent >= 0 ? world_[l.parent] * local_pose(l, q) : local_pose(l, q);
            for (size_t s : link_shapes_[i]) {
                objects_[s]->setTransform(world_[i] * e_.shapes[s].offset);
                objects_[s]->computeAABB();
            }
        }
    }

    const Export &e_;
    const CaseDef &c_;
    const FclScene *scene_;
    mutable std::vector<double> full_;
    mutable std::vector<Eigen::Isometry3d> world_;
    std::vector<std::vector<size_t>> link_shapes_;
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
};

// ---- state spaces with the crate's metrics (as compare.cpp) ---------------------------------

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

// space.rs `RealVectorSpace` with continuous joints: L2 over wrapped differences, extent with
// half a period per continuous joint.
class JointSpace : public ob::RealVectorStateSpace {
public:
    explicit JointSpace(const Component &c)
        : ob::RealVectorStateSpace(c.low.size()), continuous_(c.wraps) {
        ob::RealVectorBounds b(c.low.size());
        for (unsigned i = 0; i < c.low.size(); ++i) {
            b.setLow(i, c.low[i]);
            b.setHigh(i, c.high[i]);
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

static ob::StateSpacePtr component_space(const Component &c) {
    if (!c.se2) return std::make_shared<JointSpace>(c);
    auto space = std::make_shared<ob::SE2StateSpace>();
    ob::RealVectorBounds b(2);
    b.setLow(0, c.low[0]);
    b.setHigh(0, c.high[0]);
    b.setLow(1, c.low[1]);
    b.setHigh(1, c.high[1]);
    space->setBounds(b);
    return space;
}

// One group: its own space; base and arm: their compound, weights 1 (stock segment counting).
static ob::StateSpacePtr case_space(const CaseDef &c) {
    if (c.components.size() == 1) return component_space(c.components[0]);
    auto compound = std::make_shared<ob::CompoundStateSpace>();
    for (const Component &part : c.components) compound->addSubspace(component_space(part), 1.0);
    compound->lock();
    return compound;
}

// The moving components of a full state into an OMPL state.
static void set_state(const CaseDef &c, const std::vector<double> &full, ob::State *st) {
    size_t k = 0;
    for (size_t i = 0; i < c.components.size(); ++i) {
        ob::State *part = c.components.size() == 1 ? st : st->as<ob::CompoundState>()->components[i];
        if (c.components[i].se2) {
            auto *s = part->as<ob::SE2StateSpace::StateType>();
            s->setXY(full[c.moving[k]], full[c.moving[k + 1]]);
            s->setYaw(full[c.moving[k + 2]]);
            k += 3;
        } else {
            double *v = part->as<ob::RealVectorStateSpace::StateType>()->values;
            for (size_t j = 0; j < c.components[i].low.size(); ++j) v[j] = full[c.moving[k++]];
        }
    }
}

// ---- planning -------------------------------------------------------------------------------

static long checks = 0;

struct Checker : ob::StateValidityChecker {
    const Pr2Checker *pr2;
    Checker(const ob::SpaceInformationPtr &si, const Pr2Checker *pr2)
        : ob::StateValidityChecker(si), pr2(pr2) {}
    bool isValid(const ob::State *s) const override {
        ++checks;
        return si_->satisfiesBounds(s) && pr2->valid_state(s);
    }
};

static const unsigned RECHECK_FACTOR = 4;

// Whether `path` has a state the FCL checker rejects at RECHECK_FACTOR times the planning
// segment count (not counted as planning checks).
static bool fails_recheck(const ob::StateSpacePtr &space, const Pr2Checker &pr2,
                          const og::PathGeometric &path) {
    ob::State *st = space->allocState();
    bool fails = false;
    for (size_t i = 0; i + 1 < path.getStateCount() && !fails; ++i) {
        const ob::State *a = path.getState(i), *b = path.getState(i + 1);
        unsigned steps = space->validSegmentCount(a, b) * RECHECK_FACTOR;
        for (unsigned j = 1; j < steps && !fails; ++j) {
            space->interpolate(a, b, double(j) / steps, st);
            fails = !pr2.valid_state(st);
        }
    }
    space->freeState(st);
    return fails;
}

struct Plan {
    double time;
    long checks;
    bool solved, fails;
};

// `Planner::solve(double)` (compare.cpp's call) checks the time limit from a separate thread
// for limits of a second or more, which costs about half a millisecond per plan here; the
// plain time condition is checked inline. `--threaded-ptc` measures the former.
static bool threaded_ptc = false;

static Plan plan(const Export &e, const CaseDef &c, const FclScene &scene, int seed) {
    ompl::RNG::setSeed(seed);
    ob::StateSpacePtr space = case_space(c);
    og::SimpleSetup ss(space);
    auto si = ss.getSpaceInformation();
    Pr2Checker pr2(e, c, &scene);
    ss.setStateValidityChecker(std::make_shared<Checker>(si, &pr2));
    si->setStateValidityCheckingResolution(c.resolution);
    ob::ScopedState<> start(space), goal(space);
    set_state(c, c.start, start.get());
    set_state(c, c.goal, goal.get());
    ss.setStartAndGoalStates(start, goal, 1e-6);
    auto planner = std::make_shared<og::RRTConnect>(si);
    planner->setRange(c.range);
    ss.setPlanner(planner);
    ss.setup();
    checks = 0;
    auto t0 = std::chrono::steady_clock::now();
    ob::PlannerStatus solved =
        threaded_ptc ? ss.getPlanner()->ob::Planner::solve(60.0)
                     : ss.getPlanner()->solve(ob::timedPlannerTerminationCondition(60.0));
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Plan p{dt, checks, solved == ob::PlannerStatus::EXACT_SOLUTION, false};
    if (p.solved) p.fails = fails_recheck(space, pr2, ss.getSolutionPath());
    return p;
}

// The value at fraction `q` of the sorted values (as the crate's example).
template <class T> static T quantile(std::vector<T> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::lround((v.size() - 1) * q)];
}

static void summary(const Export &e, const FclScene &scene, const std::string &kind) {
    std::vector<double> times;
    std::vector<long> plan_checks;
    int cases = 0, failing = 0, unsolved = 0, plans = 0;
    const int seeds = 30;
    for (const CaseDef &c : e.cases) {
        if (c.kind != kind) continue;
        ++cases;
        for (int s = 0; s < seeds; ++s, ++plans) {
            Plan p = plan(e, c, scene, 1000 + s);
            if (!p.solved) {
                ++unsolved;
                continue;
            }
            times.push_back(p.time);
            plan_checks.push_back(p.checks);
            failing += p.fails;
        }
    }
    if (times.empty()) return;
    std::printf("ompl %-8s %-9s fcl%s: %3d cases x %d seeds | median %8.3f ms | p90 %8.3f ms | "
                "median %6ld checks | %d of %zu fail a %ux re-check | %d unsolved\n",
                e.cases.front().fixture.c_str(), kind.c_str(), threaded_ptc ? " (thread)" : "",
                cases, seeds, quantile(times, 0.5) * 1e3, quantile(times, 0.9) * 1e3,
                quantile(plan_checks, 0.5), failing, times.size(), RECHECK_FACTOR, unsolved);
    std::fflush(stdout);
}

// The FCL checker against the exported verdicts of the crate's exact checker.
static int agreement(const Export &e, const FclScene &scene) {
    int disagree = 0, total = 0, invalid = 0;
    for (const CaseDef &c : e.cases) {
        Pr2Checker pr2(e, c, &scene);
        for (const AgreeState &s : c.states) {
            bool ours = pr2.valid(s.full.data());
            ++total;
            invalid += !s.valid;
            if (ours == s.valid) continue;
            if (++disagree > 10) continue;
            auto [distance, what] = pr2.closest(s.full.data());
            std::printf("  %s: FCL says %s, the exact checker %s; closest: %s at %.3g m\n",
                        c.name.c_str(), ours ? "valid" : "invalid", s.valid ? "valid" : "invalid",
                        what.c_str(), distance);
        }
    }
    std::printf("%s: %d of %d states disagree (%d invalid by the exact checker)\n",
                e.cases.front().fixture.c_str(), disagree, total, invalid);
    return disagree;
}

int main(int argc, char **argv) {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    bool agree = false;
    std::vector<std::string> files, kinds;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--agree") == 0) agree = true;
        else if (std::strcmp(argv[i], "--threaded-ptc") == 0) threaded_ptc = true;
        else if (std::strcmp(argv[i], "--kind") == 0 && i + 1 < argc) kinds.emplace_back(argv[++i]);
        else files.emplace_back(argv[i]);
    }
    if (files.empty()) {
        std::fprintf(stderr,
                     "usage: %s [--agree] [--threaded-ptc] [--kind base|arm|base+arm]... "
                     "EXPORT.txt...\n",
                     argv[0]);
        return 2;
    }
    if (kinds.empty()) kinds = {"base", "arm", "base+arm"};
    int disagreements = 0;
    for (const std::string &f : files) {
        Export e = read_export(f);
        if (e.cases.empty()) continue;
        FclScene scene(e.obstacles);
        if (agree) {
            disagreements += agreement(e, scene);
            continue;
        }
        for (const std::string &kind : kinds) summary(e, scene, kind);
    }
    return disagreements == 0 ? 0 : 1;
}
