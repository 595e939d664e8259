from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.change_explanation_view import ChangeExplanationView
from ...models.change_request import ChangeRequest
from ...models.problem import Problem
from ...types import Response


def _get_kwargs(
    *,
    body: ChangeRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/evaluate/change",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ChangeExplanationView | Problem | None:
    if response.status_code == 200:
        response_200 = ChangeExplanationView.from_dict(response.json())

        return response_200

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[ChangeExplanationView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: ChangeRequest,
) -> Response[ChangeExplanationView | Problem]:
    """Explains why the decision of `after` differs from that of `before` (two `POST /v1/evaluate`
    bodies with the same options and semantics): both decisions, whether the options' order
    changed, and the minimal sufficient, counterfactual and necessary sets of arguments
    (Kampik, Čyras & Ruiz Alarcón 2024), each counterfactual with a sentence.

     A change explanation reads each state as the QBAF of its present arguments: an argument a
    framework declares but a session has not activated is the same as one a request leaves out, so
    `POST /v1/evaluate/change`, a session event's explanation and what-if give the same sets for the
    same change. Undoing an argument restores its presence, base score and relations into arguments
    the earlier state has; a relation into an argument only the new state has belongs to that new
    argument, and a relation into an argument only the earlier state had comes back only when both
    its ends are undone. This is the reversal of the authors' library QBAF-Py: a new argument `n`
    that `a` supports is explained by `{n}` alone, because the support arrived with `n`; undoing the
    withdrawal of `n` needs both `n` and `a`'s support of it (sufficient `{a}`, `{n}`, counterfactual
    `{a, n}`). The search checks subsets by increasing size within a 2 s time budget, is exact while
    the budget lasts, and reports what it covered in `search`.

    With API keys on, needs a key of role `robot` or above.

    Args:
        body (ChangeRequest): Body of `POST /v1/evaluate/change`: two `POST /v1/evaluate` bodies
            with the same options and
            semantics (their `explain`, `counterfactuals` and `topics` are not used here). Example:
            {'after': {'arguments': [{'id': 'r', 'label': 'Repeat the test'}, {'id': 'not_r', 'label':
            'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures',
            'owner': 'caregiver'}, {'base_score': 0.9, 'id': 'T3', 'label': 'Lost balance in the SPPB
            standing-balance test', 'owner': 'task'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}, {'from': 'T3', 'to': 'r', 'type': 'attack'}, {'from': 'T3', 'to': 'not_r',
            'type': 'support'}]}, 'before': {'arguments': [{'id': 'r', 'label': 'Repeat the test'},
            {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking
            tests after failures', 'owner': 'caregiver'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ChangeExplanationView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: ChangeRequest,
) -> ChangeExplanationView | Problem | None:
    """Explains why the decision of `after` differs from that of `before` (two `POST /v1/evaluate`
    bodies with the same options and semantics): both decisions, whether the options' order
    changed, and the minimal sufficient, counterfactual and necessary sets of arguments
    (Kampik, Čyras & Ruiz Alarcón 2024), each counterfactual with a sentence.

     A change explanation reads each state as the QBAF of its present arguments: an argument a
    framework declares but a session has not activated is the same as one a request leaves out, so
    `POST /v1/evaluate/change`, a session event's explanation and what-if give the same sets for the
    same change. Undoing an argument restores its presence, base score and relations into arguments
    the earlier state has; a relation into an argument only the new state has belongs to that new
    argument, and a relation into an argument only the earlier state had comes back only when both
    its ends are undone. This is the reversal of the authors' library QBAF-Py: a new argument `n`
    that `a` supports is explained by `{n}` alone, because the support arrived with `n`; undoing the
    withdrawal of `n` needs both `n` and `a`'s support of it (sufficient `{a}`, `{n}`, counterfactual
    `{a, n}`). The search checks subsets by increasing size within a 2 s time budget, is exact while
    the budget lasts, and reports what it covered in `search`.

    With API keys on, needs a key of role `robot` or above.

    Args:
        body (ChangeRequest): Body of `POST /v1/evaluate/change`: two `POST /v1/evaluate` bodies
            with the same options and
            semantics (their `explain`, `counterfactuals` and `topics` are not used here). Example:
            {'after': {'arguments': [{'id': 'r', 'label': 'Repeat the test'}, {'id': 'not_r', 'label':
            'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures',
            'owner': 'caregiver'}, {'base_score': 0.9, 'id': 'T3', 'label': 'Lost balance in the SPPB
            standing-balance test', 'owner': 'task'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}, {'from': 'T3', 'to': 'r', 'type': 'attack'}, {'from': 'T3', 'to': 'not_r',
            'type': 'support'}]}, 'before': {'arguments': [{'id': 'r', 'label': 'Repeat the test'},
            {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking
            tests after failures', 'owner': 'caregiver'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ChangeExplanationView | Problem
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: ChangeRequest,
) -> Response[ChangeExplanationView | Problem]:
    """Explains why the decision of `after` differs from that of `before` (two `POST /v1/evaluate`
    bodies with the same options and semantics): both decisions, whether the options' order
    changed, and the minimal sufficient, counterfactual and necessary sets of arguments
    (Kampik, Čyras & Ruiz Alarcón 2024), each counterfactual with a sentence.

     A change explanation reads each state as the QBAF of its present arguments: an argument a
    framework declares but a session has not activated is the same as one a request leaves out, so
    `POST /v1/evaluate/change`, a session event's explanation and what-if give the same sets for the
    same change. Undoing an argument restores its presence, base score and relations into arguments
    the earlier state has; a relation into an argument only the new state has belongs to that new
    argument, and a relation into an argument only the earlier state had comes back only when both
    its ends are undone. This is the reversal of the authors' library QBAF-Py: a new argument `n`
    that `a` supports is explained by `{n}` alone, because the support arrived with `n`; undoing the
    withdrawal of `n` needs both `n` and `a`'s support of it (sufficient `{a}`, `{n}`, counterfactual
    `{a, n}`). The search checks subsets by increasing size within a 2 s time budget, is exact while
    the budget lasts, and reports what it covered in `search`.

    With API keys on, needs a key of role `robot` or above.

    Args:
        body (ChangeRequest): Body of `POST /v1/evaluate/change`: two `POST /v1/evaluate` bodies
            with the same options and
            semantics (their `explain`, `counterfactuals` and `topics` are not used here). Example:
            {'after': {'arguments': [{'id': 'r', 'label': 'Repeat the test'}, {'id': 'not_r', 'label':
            'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures',
            'owner': 'caregiver'}, {'base_score': 0.9, 'id': 'T3', 'label': 'Lost balance in the SPPB
            standing-balance test', 'owner': 'task'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}, {'from': 'T3', 'to': 'r', 'type': 'attack'}, {'from': 'T3', 'to': 'not_r',
            'type': 'support'}]}, 'before': {'arguments': [{'id': 'r', 'label': 'Repeat the test'},
            {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking
            tests after failures', 'owner': 'caregiver'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ChangeExplanationView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: ChangeRequest,
) -> ChangeExplanationView | Problem | None:
    """Explains why the decision of `after` differs from that of `before` (two `POST /v1/evaluate`
    bodies with the same options and semantics): both decisions, whether the options' order
    changed, and the minimal sufficient, counterfactual and necessary sets of arguments
    (Kampik, Čyras & Ruiz Alarcón 2024), each counterfactual with a sentence.

     A change explanation reads each state as the QBAF of its present arguments: an argument a
    framework declares but a session has not activated is the same as one a request leaves out, so
    `POST /v1/evaluate/change`, a session event's explanation and what-if give the same sets for the
    same change. Undoing an argument restores its presence, base score and relations into arguments
    the earlier state has; a relation into an argument only the new state has belongs to that new
    argument, and a relation into an argument only the earlier state had comes back only when both
    its ends are undone. This is the reversal of the authors' library QBAF-Py: a new argument `n`
    that `a` supports is explained by `{n}` alone, because the support arrived with `n`; undoing the
    withdrawal of `n` needs both `n` and `a`'s support of it (sufficient `{a}`, `{n}`, counterfactual
    `{a, n}`). The search checks subsets by increasing size within a 2 s time budget, is exact while
    the budget lasts, and reports what it covered in `search`.

    With API keys on, needs a key of role `robot` or above.

    Args:
        body (ChangeRequest): Body of `POST /v1/evaluate/change`: two `POST /v1/evaluate` bodies
            with the same options and
            semantics (their `explain`, `counterfactuals` and `topics` are not used here). Example:
            {'after': {'arguments': [{'id': 'r', 'label': 'Repeat the test'}, {'id': 'not_r', 'label':
            'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures',
            'owner': 'caregiver'}, {'base_score': 0.9, 'id': 'T3', 'label': 'Lost balance in the SPPB
            standing-balance test', 'owner': 'task'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}, {'from': 'T3', 'to': 'r', 'type': 'attack'}, {'from': 'T3', 'to': 'not_r',
            'type': 'support'}]}, 'before': {'arguments': [{'id': 'r', 'label': 'Repeat the test'},
            {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id': 'CG5', 'label': 'Allow retaking
            tests after failures', 'owner': 'caregiver'}], 'options': ['r', 'not_r'], 'relations':
            [{'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ChangeExplanationView | Problem
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
