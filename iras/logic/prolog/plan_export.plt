:- begin_tests(plan_export, [setup(toy_domain), cleanup(no_toy_domain)]).

:- use_module(library(lists), [member/2, memberchk/2]).
:- use_module(plan_export).
:- use_module(actions).

toy_rule(rule(e_p(X),
              template(_, e_make(X), [], uncertainty_check(none, []), [e_p(X)], [e_q]),
              [])).
toy_rule(rule(e_q,
              template(_, e_getq, [], uncertainty_check(none, []), [e_q], []),
              [])).
toy_rule(rule(e_done,
              template(Id, e_use, [goal(_, Id, [e_q], [member(G, [g1, g2])], [reach(G)])],
                       uncertainty_check(use, [G]), [e_done], []),
              [plan_var(G, grasp)])).

toy_domain :- forall(toy_rule(R), assertz(actions:R)).
no_toy_domain :-
    forall(member(H, [e_p(_), e_q, e_done]), retractall(actions:rule(H, _, _))).

test(term_json_compound, J = _{f: holding, args: [peg, g1, [_{f: (-), args: [a, b]}]]}) :-
    term_json(holding(peg, g1, [a-b]), J).

test(term_json_var_is_null, J == null) :-
    term_json(_, J).

test(plan_dict_keys) :-
    plan_dict([e_p(a), e_done], [initial([])], D),
    D.ok == true,
    forall(member(K, [actions, prior_to, variables, neq, kinematic_constraints, links,
                      declobbered, stats, goal, initial]),
           get_dict(K, D, _)).

test(plan_dict_actions, [nondet]) :-
    plan_dict([e_p(a), e_done], [initial([])], D),
    length(D.actions, 3),
    forall(member(A, D.actions),
           ( atom(A.id), atom(A.name), is_list(A.args), is_list(A.pre),
             is_list(A.add), is_list(A.del), string(A.text) )),
    member(U, D.actions), U.name == e_use,
    U.uncertainty_check = _{f: uncertainty_check, args: [use, [grasp_1]]},
    U.geometric = [_{f: member, args: [grasp_1, [g1, g2]]}].

test(plan_dict_variables, L == [g1, g2]) :-
    plan_dict([e_done], [initial([e_q])], D),
    L = D.variables.grasp_1.

test(plan_dict_kinematic, K = [_{action: a1, constraint: _{f: reach, args: [grasp_1]},
                                  text: "reach(grasp_1)"}]) :-
    plan_dict([e_done], [initial([e_q])], D),
    K = D.kinematic_constraints.

test(plan_dict_prior_to_pairs) :-
    plan_dict([e_p(a), e_done], [initial([])], D),
    D.prior_to \== [],
    forall(member(P, D.prior_to), P = [_, _]).

test(plan_dict_goal_and_initial, [G == [e_done], I == [e_q]]) :-
    plan_dict([e_done], [initial([e_q])], D),
    G = D.goal, I = D.initial.

test(plan_dict_no_plan, [nondet]) :-
    plan_dict([e_nothing], [initial([])], D),
    D.ok == false,
    string(D.reason),
    sub_string(D.reason, _, _, _, "e_nothing").

test(goal_text) :-
    goal_plan_dict("[e_p(b)]", [initial([])], D),
    D.ok == true,
    [A] = D.actions,
    A.args == [b].

test(goal_name_known, [nondet]) :-
    goal_plan_dict("peg_in_block_clamp", [max_nodes(1)], D),
    is_dict(D).

test(goal_text_syntax_error, [error(syntax_error(_))]) :-
    goal_plan_dict("[e_p(", [], _).

test(schemas_cover_the_six_actions) :-
    action_schemas(S),
    forall(member(N, [locate, pickup, putdown, fixture, unfixture, assemble]),
           ( member(D, S), D.name == N )).

test(schemas_use_numbered_vars) :-
    action_schemas(S),
    member(D, S), D.name == e_make, !,
    D.params = [_{var: 0}],
    D.add = [_{f: e_p, args: [_{var: 0}]}],
    D.del == [e_q].

:- end_tests(plan_export).
