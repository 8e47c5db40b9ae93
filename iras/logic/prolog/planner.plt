:- begin_tests(planner, [setup(toy_domain), cleanup(no_toy_domain)]).

/*  The planner's search on small abstract domains (fluents t_*), built so
    that each declobbering case is the only way out, and on the cell's goals
    that need no geometry (an unknown fixture). The real goals of goals.pl
    are planned in tests/planning (they need the geometric predicates).
*/

:- use_module(library(lists), [member/2, memberchk/2]).
:- use_module(library(apply), [maplist/2]).
:- use_module(library(time), [call_with_time_limit/2]).
:- use_module(planner).
:- use_module(actions).
:- use_module(goals).

toy_rule(rule(t_p(X),
              template(_, t_make(X), [], uncertainty_check(none, []), [t_p(X)], [t_q]),
              [])).
toy_rule(rule(t_q,
              template(_, t_getq, [], uncertainty_check(none, []), [t_q], []),
              [])).
toy_rule(rule(t_done,
              template(Id, t_use, [goal(_, Id, [t_q], [], [])],
                       uncertainty_check(none, []), [t_done], []),
              [])).
toy_rule(rule(t_r,
              template(_, t_clear(Y), [], uncertainty_check(none, []), [t_r], [t_s(Y)]),
              [plan_var(Y, thing), member(Y, [a, b])])).
toy_rule(rule(t_x,
              template(_, t_setx, [], uncertainty_check(none, []), [t_x], [t_y]),
              [])).
toy_rule(rule(t_y,
              template(_, t_sety, [], uncertainty_check(none, []), [t_y], [t_x]),
              [])).
toy_rule(rule(t_k(X),
              template(_, t_kin(X), [goal(_, _, [t_q], [], [reachable(X)])],
                       uncertainty_check(none, []), [t_k(X)], []),
              [])).

%  Empty label sets: t_mate's only rule posts an empty grasp set (as the assemble rule does
%  when geo(mate_grasps(...)) is []); t_top needs t_fix, whose only rule posts one too;
%  t_alt has a second rule without one (but its preconditions clobber each other).
toy_rule(rule(t_mate(P),
              template(Id, assemble(P, t_base, t_mate_1, [0, 0, -1]),
                       [goal(_, Id, [t_hold(P, G)], [member(G, [])], [])],
                       uncertainty_check(none, []), [t_mate(P)], []),
              [plan_var(G, grasp)])).
toy_rule(rule(t_fix(P),
              template(Id, fixture(P, t_vise, [t_a-t_b], _, _),
                       [goal(_, Id, [t_hold(P, G)], [member(G, [])], [])],
                       uncertainty_check(none, []), [t_fix(P)], []),
              [plan_var(G, grasp)])).
toy_rule(rule(t_top,
              template(Id, t_finish_top, [goal(_, Id, [t_fix(t_part)], [], [])],
                       uncertainty_check(none, []), [t_top], []),
              [])).
toy_rule(rule(t_hold(P, G),
              template(_, t_take(P, G), [], uncertainty_check(none, []), [t_hold(P, G)], []),
              [plan_var(G, grasp)])).
toy_rule(rule(t_alt,
              template(_, t_alt_empty, [], uncertainty_check(none, []), [t_alt], []),
              [plan_var(S, slot), member(S, [])])).
toy_rule(rule(t_alt,
              template(Id, t_alt_other, [goal(_, Id, [t_x, t_y], [], [])],
                       uncertainty_check(none, []), [t_alt], []),
              [])).

toy_domain :-
    forall(toy_rule(R), assertz(actions:R)).

no_toy_domain :-
    forall(member(H, [t_p(_), t_q, t_done, t_r, t_x, t_y, t_k(_), t_mate(_), t_fix(_),
                      t_top, t_alt, t_hold(_, _)]),
           retractall(actions:rule(H, _, _))).

plan_of(Goal, Init, Plan) :-
    plan_result(Goal, Plan, [initial(Init)]),
    Plan = plan(_, _, _, _, _).

declobbered(plan(_, _, _, _, Stats), Kinds) :-
    memberchk(declobbered-D, Stats),
    findall(K, member(_-K, D), Kinds).

names(plan(As, _, _, _, _), Names) :-
    findall(N, member(action(_, N, _, _, _, _, _, _), As), Names).

test(single_step, Names == [t_make]) :-
    plan_of([t_p(a)], [], P),
    names(P, Names).

test(goal_in_initial_state_needs_no_action, As == []) :-
    plan_of([t_q], [t_q], plan(As, _, _, _, _)).

%  t_use needs t_q from t_getq; t_make(a) deletes it and is unordered:
%  promotion puts the consumer t_use before the clobberer t_make.
test(promotion, [Kinds == [promotion], Before == true]) :-
    plan_of([t_p(a), t_done], [], P),
    declobbered(P, Kinds),
    P = plan(As, PriorTo, _, _, _),
    memberchk(action(Use, t_use, _, _, _, _, _, _), As),
    memberchk(action(Make, t_make, _, _, _, _, _, _), As),
    ( memberchk(Use-Make, PriorTo) -> Before = true ; Before = false ).

%  The consumer of t_q is the finish step, so the clobberer t_make(a) can
%  only be demoted before the establisher t_getq.
test(demotion, [Kinds == [demotion], Before == true]) :-
    plan_of([t_p(a), t_q], [], P),
    declobbered(P, Kinds),
    P = plan(As, PriorTo, _, _, _),
    memberchk(action(Make, t_make, _, _, _, _, _, _), As),
    memberchk(action(Get, t_getq, _, _, _, _, _, _), As),
    ( memberchk(Make-Get, PriorTo) -> Before = true ; Before = false ).

%  t_s(a) is initial, t_clear(Y) deletes t_s(Y): neither order helps (the
%  link runs from the start to the finish step), so Y must not be a.
test(separation, [Kinds == [separation], Labels == [b], Neq == [neq(thing_1, a)]]) :-
    plan_of([t_r, t_s(a)], [t_s(a)], P),
    declobbered(P, Kinds),
    P = plan(_, _, Vars, _, Stats),
    memberchk(thing_1-Labels, Vars),
    memberchk(neq-Neq, Stats).

%  t_q is initial and consumed by the finish step; t_make(a) deletes it and
%  no order or separation can help: a white knight t_getq after t_make
%  re-establishes it.
test(white_knight, [Kinds == [white_knight], Order == true]) :-
    plan_of([t_q, t_p(a)], [t_q], P),
    declobbered(P, Kinds),
    P = plan(As, PriorTo, _, _, Stats),
    memberchk(action(Make, t_make, _, _, _, _, _, _), As),
    memberchk(action(Get, t_getq, _, _, _, _, _, _), As),
    ( memberchk(Make-Get, PriorTo) -> Order = true ; Order = false ),
    memberchk(links-Links, Stats),
    memberchk(link(Get, t_q, finish), Links).

%  Two steps that undo each other: no plan exists; the search ends within
%  its bound with the reason, well within the time limit.
test(unsolvable_ends_within_bound, Reason = no_plan_within(max_actions(5))) :-
    call_with_time_limit(20, plan_result([t_x, t_y], R, [initial([]), max_actions(5)])),
    R = no_plan(Reason).

test(no_rule_for_goal, Reason = unachievable(t_nothing, _)) :-
    plan_result([t_nothing], no_plan(Reason), [initial([])]).

%  A fixture the cell does not have: "no plan" and why, before any search.
test(missing_fixture_reason,
     Reason = unachievable(fixtured(block, vise, [], _, _), no_such_fixture(vise))) :-
    call_with_time_limit(20, plan_result([fixtured(block, vise, [], _, _)], R, [])),
    R = no_plan(Reason).

test(node_limit_is_reported, R = no_plan(node_limit(3))) :-
    plan_result([t_x, t_y], R, [initial([]), max_actions(5), max_nodes(3)]).

%  A rule whose label set is empty names it in the reason, not the bound the search hit.
test(empty_mate_grasp_set_is_the_reason,
     Reason == empty_label_set('no grasp of t_peg permits the mate t_mate_1',
                               [empty(grasp, t_peg, mate(t_mate_1))])) :-
    plan_result([t_mate(t_peg)], no_plan(Reason), [initial([])]).

%  ... also when the empty set is on the only rule of a precondition.
test(empty_set_of_a_precondition_is_the_reason,
     Reason = empty_label_set(Text, [empty(grasp, t_part, fixture(t_vise, [t_a-t_b]))])) :-
    plan_result([t_top], no_plan(Reason), [initial([]), max_actions(4)]),
    Reason = empty_label_set(Text, _),
    sub_atom(Text, _, _, _, 'no grasp of t_part permits fixturing it in t_vise').

%  An empty set on one of two rules is not the reason: the other might have served.
test(empty_set_on_one_of_two_rules_is_not_the_reason,
     Reason == no_plan_within(max_actions(4))) :-
    plan_result([t_alt], no_plan(Reason), [initial([]), max_actions(4)]).

test(plan_fails_when_no_plan, [fail]) :-
    plan([t_nothing], _, [initial([])]).

test(kinematic_constraints_posted_not_evaluated, Kin == [kin(a1, reachable(c))]) :-
    plan_of([t_k(c)], [t_q], plan(_, _, _, Kin, _)).

test(plan_is_ground) :-
    plan_of([t_r, t_s(a), t_p(a), t_done], [t_s(a)], P),
    ground(P).

test(every_prior_to_names_a_planned_action) :-
    plan_of([t_p(a), t_done], [], plan(As, PriorTo, _, _, _)),
    forall(member(A-B, PriorTo),
           ( memberchk(action(A, _, _, _, _, _, _, _), As),
             memberchk(action(B, _, _, _, _, _, _, _), As) )).

test(label_set_of_unconstrained_var, L == any) :-
    label_set(_, L).

test(label_set_intersection, L == [b]) :-
    planner:restrict(X, [a, b, c]),
    planner:restrict(X, [b, d]),
    label_set(X, L).

test(label_set_empty_fails, [fail]) :-
    planner:restrict(X, [a]),
    planner:restrict(X, [b]).

test(label_set_checked_on_unification, [fail]) :-
    planner:restrict(X, [a, b]),
    X = c.

test(default_bound_minimum, N == 4) :-
    default_bound([t_q], N).

test(bad_options, [error(type_error(list, foo))]) :-
    plan_result([t_q], _, foo).

test(node_inspection, [nondet]) :-
    plan_node([t_p(a), t_done], N, [initial([])]),
    N = node([], _, _, _, _, _, _, _),
    with_output_to(string(S), print_node(N)),
    sub_string(S, _, _, _, "Rationale").

%  The paper's goal in the real domain (geometry through the bridge): the six
%  actions of Fig. 14(a) and five prior_to pairs.
test(paper_goal, [nondet, Names == [assemble, fixture, locate, locate, pickup, pickup], N == 5]) :-
    goals:goal(peg_in_block_clamp, G),
    plan(G, plan(As, PriorTo, Vars, _, _)),
    findall(Nm, member(action(_, Nm, _, _, _, _, _, _), As), Ns),
    msort(Ns, Names),
    length(PriorTo, N),
    memberchk(fpos_0-[_], Vars),
    memberchk(fpos_1-[_], Vars).

%  The paper's goal with the geometry faked to give no grasp of the peg that is free of the
%  fixtured block at the mate (geo/2 answers from its memo): the reason names the mate.
test(paper_goal_without_mate_grasps,
     [ setup(fake_no_mate_grasps(Call)), cleanup(retractall(actions:geo_memo(Call, _))),
       Reason == empty_label_set('no grasp of peg permits the mate peg_in_block_hole',
                                 [empty(grasp, peg, mate(peg_in_block_hole))]) ]) :-
    once(goals:goal(peg_in_block_clamp, G)),
    plan_result(G, no_plan(Reason), []).

fake_no_mate_grasps(Call) :-
    once(goals:goal(peg_in_block_clamp, [G])),
    arg(7, G, fixture(F)),
    arg(8, G, contact_face_pairs(Pairs)),
    Call = mate_grasps(peg, peg_in_block_hole, F, Pairs),
    retractall(actions:geo_memo(Call, _)),
    assertz(actions:geo_memo(Call, [])).

:- end_tests(planner).
